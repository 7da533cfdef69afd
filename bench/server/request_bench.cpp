// What the security checks cost per request (docs/api.md, "Security"), against the request they
// guard, in the same process:
//   checks    the Host and Origin rules, the token, the media type and the nesting scan of a
//             body, as the server runs them before routing
//   request   a whole keep-alive HTTP request to the daemon's HTTP server on loopback (parse,
//             checks, route, handler, response, the client's read): the baseline
// for a GET with an allowed Host, Origin and token, and for a POST of a JSON body of a
// template example's size (13 kB); and, for scale, parsing that body (as its stage does anyway). The
// ratio checks / request (real time) is the figure to compare.
#include <benchmark/benchmark.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <marionette/json_limits.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "http/access_policy.hpp"
#include "http/server.hpp"

namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = marionette::http;
using tcp = asio::ip::tcp;

const std::string token = "a-token-of-32-characters-for-you";

// An example's worth of JSON: 120 rows of 9 features (about 13 kB).
const std::string& example_body() {
  static const std::string body = [] {
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < 120; ++i) rows.push_back(std::vector<double>(9, 0.123456 * i));
    return nlohmann::json{{"features", rows}}.dump();
  }();
  return body;
}

// The checks of one request, as server.cpp makes them.
bool checks(const http::access_rules& rules, std::string_view host, std::string_view origin,
            std::string_view authorization, std::string_view content_type, std::string_view body) {
  if (http::refuse_host(host, rules)) return false;
  if (http::refuse_origin(!origin.empty(), origin, host, rules)) return false;
  if (!http::bearer_matches(authorization, token)) return false;
  if (!body.empty()) {
    if (!http::media_type_is(content_type, "application/json")) return false;
    if (marionette::sdk::json_nests_deeper_than(body, marionette::sdk::json_max_depth)) return false;
  }
  return true;
}

void BM_Checks(benchmark::State& state) {
  const http::access_rules rules{{"marionette.lan"}, {"https://studio.example"}};
  const bool with_body = state.range(0) != 0;
  const std::string body = with_body ? example_body() : "";
  const std::string authorization = "Bearer " + token;
  for (auto _ : state) {
    const bool ok = checks(rules, "localhost:8080", "http://localhost:5173", authorization,
                           with_body ? "application/json; charset=utf-8" : "", body);
    benchmark::DoNotOptimize(ok);
  }
  state.SetLabel(with_body ? "POST with a JSON body" : "GET");
  state.counters["body_bytes"] = static_cast<double>(body.size());
}
BENCHMARK(BM_Checks)->Arg(0)->Arg(1);

// For scale: parsing the same body, which the stage that takes it does anyway.
void BM_ParseBody(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(nlohmann::json::parse(example_body()));
  state.SetLabel("the same JSON body");
  state.counters["body_bytes"] = static_cast<double>(example_body().size());
}
BENCHMARK(BM_ParseBody);

// A daemon's HTTP server with two routes, on one network thread.
struct server_under_test {
  asio::io_context ioc{1};
  std::unique_ptr<http::server> server;
  std::thread thread;
  server_under_test() {
    marionette::config::server_settings s;
    s.port = 0;
    s.threads = 1;
    s.max_requests_per_connection = 1u << 30;  // one keep-alive connection for the whole run
    s.api_token = token;
    s.allowed_hosts = {"marionette.lan"};
    s.allowed_origins = {"https://studio.example"};
    http::route_table routes;
    routes.add("GET", "/api/health", false, "", [](const http::request_context&, http::responder respond) {
      respond(http::json_response(beast::http::status::ok, {{"status", "ok"}}));
    });
    routes.add(
        "POST", "/api/templates/{name}/examples", true, "application/json",
        [](const http::request_context& ctx, http::responder respond) {
          respond(http::json_response(beast::http::status::created, {{"bytes", ctx.req->body().size()}}));
        });
    server = std::make_unique<http::server>(ioc, s, std::move(routes),
                                            std::map<std::string, marionette::ws::hub*>{});
    server->start();
    thread = std::thread([this] { ioc.run(); });
  }
  ~server_under_test() {
    server->shutdown();
    ioc.stop();
    thread.join();
  }
};

void BM_Request(benchmark::State& state) {
  static server_under_test daemon;
  const bool with_body = state.range(0) != 0;
  asio::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({asio::ip::make_address("127.0.0.1"), daemon.server->port()});
  socket.set_option(tcp::no_delay(true));
  beast::http::request<beast::http::string_body> req{
      with_body ? beast::http::verb::post : beast::http::verb::get,
      with_body ? "/api/templates/digit0/examples" : "/api/health", 11};
  req.set(beast::http::field::host, "localhost:8080");
  req.set(beast::http::field::origin, "http://localhost:5173");
  req.set(beast::http::field::authorization, "Bearer " + token);
  if (with_body) {
    req.set(beast::http::field::content_type, "application/json; charset=utf-8");
    req.body() = example_body();
  }
  req.prepare_payload();
  beast::flat_buffer buffer;
  for (auto _ : state) {
    beast::http::write(socket, req);
    beast::http::response<beast::http::string_body> res;
    beast::http::read(socket, buffer, res);
    if (res.result_int() / 100 != 2) state.SkipWithError("the request was refused");
  }
  state.SetLabel(with_body ? "POST with a JSON body" : "GET");
}
BENCHMARK(BM_Request)->Arg(0)->Arg(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
