// The route table of the REST API: patterns such as "/api/templates/{name}" mapped per method to
// handlers. Matching tells apart "no such path" (404) from "path exists, method does not" (405
// with the Allow list). Routes are added at start-up; matching is read-only and thread-safe.
// The routes live on the heap and move with the table, so a handler may keep a pointer to
// routes() (GET /api/routes lists the table it is served from).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace marionette::http {

using route_params = std::vector<std::pair<std::string, std::string>>;

// Decodes %XX escapes (and '+' stays '+'); nullopt for a malformed escape or a NUL byte.
std::optional<std::string> percent_decode(std::string_view text);

template <class Handler>
class router {
 public:
  struct route {
    std::string method;
    std::string pattern;
    bool mutating = false;  // needs the API token when one is configured
    std::string consumes;   // required Content-Type of a body ("" = any)
    Handler handler;
    std::string owner;                  // "pipeline/stage" that serves it; "" = the daemon itself
    std::vector<std::string> segments;  // split pattern; "{x}" segments capture
  };

  struct match {
    const route* found = nullptr;
    route_params params;
    std::vector<std::string> allowed;  // methods of the path when found is null (405)
  };

  void add(std::string method, std::string pattern, bool mutating, std::string consumes, Handler handler,
           std::string owner = {}) {
    route r{std::move(method),  std::move(pattern), mutating, std::move(consumes),
            std::move(handler), std::move(owner),   {}};
    r.segments = split(r.pattern);
    routes_->push_back(std::move(r));
  }

  // `path` is the raw path (no query); segments are percent-decoded before capture.
  match find(std::string_view method, std::string_view path) const {
    match m;
    const std::vector<std::string> parts = split(path);
    for (const route& r : *routes_) {
      route_params params;
      if (!matches(r, parts, params)) continue;
      if (r.method == method || (method == "HEAD" && r.method == "GET")) {
        m.found = &r;
        m.params = std::move(params);
        return m;
      }
      m.allowed.push_back(r.method);
    }
    return m;
  }

  const std::vector<route>& routes() const { return *routes_; }

 private:
  static std::vector<std::string> split(std::string_view path) {
    std::vector<std::string> out;
    size_t i = 0;
    while (i < path.size()) {
      if (path[i] == '/') {
        ++i;
        continue;
      }
      const size_t j = path.find('/', i);
      out.emplace_back(path.substr(i, j == std::string_view::npos ? std::string_view::npos : j - i));
      if (j == std::string_view::npos) break;
      i = j;
    }
    return out;
  }

  static bool matches(const route& r, const std::vector<std::string>& parts, route_params& params) {
    if (parts.size() != r.segments.size()) return false;
    for (size_t i = 0; i < parts.size(); ++i) {
      const std::string& seg = r.segments[i];
      if (seg.size() > 2 && seg.front() == '{' && seg.back() == '}') {
        auto value = percent_decode(parts[i]);
        if (!value || value->empty()) return false;
        params.emplace_back(seg.substr(1, seg.size() - 2), std::move(*value));
      } else if (seg != parts[i]) {
        return false;
      }
    }
    return true;
  }

  std::unique_ptr<std::vector<route>> routes_ = std::make_unique<std::vector<route>>();
};

}  // namespace marionette::http
