#include "http/static_files.hpp"

#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <sstream>

namespace marionette::http {

namespace fs = std::filesystem;

static_files::static_files(fs::path root) {
  if (root.empty()) return;  // no viewer: serve nothing, never the working folder
  std::error_code ec;
  root_ = fs::weakly_canonical(fs::absolute(root), ec);
  if (ec) root_ = fs::absolute(root);
}

std::string_view static_files::content_type(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html" || ext == ".htm") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json" || ext == ".map") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".wasm") return "application/wasm";
  if (ext == ".txt" || ext == ".md") return "text/plain; charset=utf-8";
  if (ext == ".bvh") return "text/plain; charset=utf-8";
  if (ext == ".csv") return "text/csv; charset=utf-8";
  if (ext == ".vrm" || ext == ".glb") return "model/gltf-binary";
  if (ext == ".gltf") return "model/gltf+json";
  if (ext == ".yaml" || ext == ".yml") return "application/yaml";
  return "application/octet-stream";
}

response static_files::serve(const request& req, std::string_view raw_path) const {
  const unsigned version = req.version();
  auto decoded = percent_decode(raw_path);
  if (!decoded || decoded->empty() || decoded->front() != '/')
    return error_response(beast_http::status::bad_request, "invalid path", nullptr, version);
  // Refuse any ".." segment outright rather than normalising it away.
  std::string_view p = *decoded;
  for (size_t i = 0; i < p.size();) {
    const size_t j = std::min(p.find('/', i + 1), p.size());
    const std::string_view seg = p.substr(i + 1, j - i - 1);
    if (seg == ".." || seg.find('\\') != std::string_view::npos)
      return error_response(beast_http::status::not_found, "not found", std::string(raw_path), version);
    i = j;
  }
  if (root_.empty())
    return error_response(beast_http::status::not_found, "not found", std::string(raw_path), version);
  std::string relative = decoded->substr(1);
  if (relative.empty() || relative.back() == '/') relative += "index.html";
  fs::path file = root_ / relative;
  std::error_code ec;
  if (fs::is_directory(file, ec)) file /= "index.html";
  const fs::path real = fs::weakly_canonical(file, ec);
  const auto inside = [&](const fs::path& f) {
    const auto r = std::mismatch(root_.begin(), root_.end(), f.begin(), f.end());
    return r.first == root_.end();
  };
  if (ec || !inside(real) || !fs::is_regular_file(real, ec))
    return error_response(beast_http::status::not_found, "not found", std::string(raw_path), version);

  const auto size = fs::file_size(real, ec);
  const auto mtime = fs::last_write_time(real, ec);
  // The file clock's epoch does not matter for an ETag, only that it changes with the file.
  const auto mtime_s = std::chrono::duration_cast<std::chrono::nanoseconds>(mtime.time_since_epoch()).count();
  const std::string etag = fmt::format("\"{:x}-{:x}\"", size, static_cast<uint64_t>(mtime_s));

  response r{beast_http::status::ok, version};
  r.set(beast_http::field::content_type, content_type(real));
  r.set(beast_http::field::etag, etag);
  // HTML revalidates each time so a new viewer shows up at once; assets may be cached briefly.
  r.set(beast_http::field::cache_control,
        real.extension() == ".html" ? "no-cache" : "public, max-age=300, must-revalidate");
  r.set("X-Content-Type-Options", "nosniff");
  if (req[beast_http::field::if_none_match] == etag) {
    r.result(beast_http::status::not_modified);
    r.prepare_payload();
    return r;
  }
  if (req.method() != beast_http::verb::head) {
    std::ifstream in(real, std::ios::binary);
    std::ostringstream data;
    data << in.rdbuf();
    r.body() = std::move(data).str();
    r.prepare_payload();
  } else {
    r.content_length(size);
  }
  return r;
}

}  // namespace marionette::http
