// Serves the viewer's files from a root folder (web/): content types by extension, caching
// headers (ETag, revalidated with If-None-Match), HEAD, and no path outside
// the root (".." segments, NUL bytes, symlinks leading out are refused). Thread-safe.
#pragma once

#include <filesystem>
#include <string_view>

#include "http/types.hpp"

namespace marionette::http {

class static_files {
 public:
  explicit static_files(std::filesystem::path root);

  // The response for a GET or HEAD of `path` (raw, percent-encoded, without query).
  response serve(const request& req, std::string_view path) const;
  const std::filesystem::path& root() const { return root_; }

  static std::string_view content_type(const std::filesystem::path& file);

 private:
  std::filesystem::path root_;
};

}  // namespace marionette::http
