#include "http/types.hpp"

namespace marionette::http {

response json_response(beast_http::status status, const nlohmann::json& body, unsigned version) {
  response r{status, version};
  r.set(beast_http::field::content_type, "application/json");
  r.set(beast_http::field::cache_control, "no-store");
  r.body() = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  r.prepare_payload();
  return r;
}

response error_response(beast_http::status status, std::string_view error, const nlohmann::json& detail,
                        unsigned version) {
  return json_response(status, {{"error", error}, {"detail", detail}}, version);
}

std::string_view request_context::param(std::string_view name) const {
  for (const auto& [key, value] : params)
    if (key == name) return value;
  return {};
}

std::optional<std::string> request_context::query_param(std::string_view name) const {
  std::string_view q = query;
  while (!q.empty()) {
    const size_t amp = q.find('&');
    const std::string_view pair = q.substr(0, amp);
    const size_t eq = pair.find('=');
    if (pair.substr(0, eq) == name) {
      if (eq == std::string_view::npos) return std::string();
      std::string value(pair.substr(eq + 1));
      for (char& c : value)
        if (c == '+') c = ' ';
      return percent_decode(value);
    }
    if (amp == std::string_view::npos) break;
    q.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

}  // namespace marionette::http
