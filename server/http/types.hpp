// The HTTP vocabulary shared by the server, the routes and the stages' REST bridge.
#pragma once

#include <atomic>
#include <boost/beast/http.hpp>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "http/router.hpp"

namespace marionette::http {

namespace beast_http = boost::beast::http;
using request = beast_http::request<beast_http::string_body>;
using response = beast_http::response<beast_http::string_body>;

// A response with a JSON body.
response json_response(beast_http::status status, const nlohmann::json& body, unsigned version = 11);
// An error response {"error": error, "detail": detail} (DESIGN.md section 6).
response error_response(beast_http::status status, std::string_view error,
                        const nlohmann::json& detail = nullptr, unsigned version = 11);

// Sends the response of one request, exactly once, from any thread. If every copy is destroyed
// without an answer (a handler lost its work, e.g. at shutdown), the client gets a 503.
class responder {
 public:
  using send_fn = std::function<void(response&&)>;
  explicit responder(send_fn send) : state_(std::make_shared<state>(std::move(send))) {}
  void operator()(response&& r) const {
    if (!state_->done.exchange(true)) state_->send(std::move(r));
  }

 private:
  struct state {
    explicit state(send_fn fn) : send(std::move(fn)) {}
    ~state() {
      if (!done.exchange(true))
        send(error_response(beast_http::status::service_unavailable, "the server is shutting down"));
    }
    send_fn send;
    std::atomic<bool> done{false};
  };
  std::shared_ptr<state> state_;
};

// What a handler gets: the request (shared, so it may travel to another thread), its route
// parameters, and the path and query split apart.
struct request_context {
  std::shared_ptr<const request> req;
  route_params params;
  std::string path;
  std::string query;
  // Starts watching for the client hanging up, and gives the flag that is set once it has: a
  // handler that queues the request calls it, to skip the request if nobody waits for it any
  // more. Call it only from inside the handler's call. Empty when the server cannot watch.
  std::function<std::shared_ptr<const std::atomic<bool>>()> watch_hang_up;

  std::string_view param(std::string_view name) const;
  // A query parameter, percent-decoded; nullopt when absent.
  std::optional<std::string> query_param(std::string_view name) const;
};

using handler = std::function<void(const request_context&, responder)>;
using route_table = router<handler>;

}  // namespace marionette::http
