#include "http/server.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <optional>

#include "http/fault_log.hpp"
#include "ws/hub.hpp"
#include "ws/session.hpp"

namespace marionette::http {

namespace asio = boost::asio;
namespace beast = boost::beast;
using tcp = asio::ip::tcp;
using beast_http::status;

struct server::shared {
  config::server_settings settings;
  const route_table* routes = nullptr;
  static_files files;
  std::map<std::string, ws::hub*> hubs;
  std::string default_hub;
  std::atomic<uint64_t> connections{0}, accepted{0}, refused{0}, requests{0}, timeouts{0}, bad_requests{0};
  std::atomic<uint64_t> by_class[6] = {};
  std::atomic<uint64_t> faults[request_fault_kinds] = {};
  fault_log fault_logs[request_fault_kinds];
  std::atomic<bool> stopping{false};

  explicit shared(config::server_settings s) : settings(std::move(s)), files(settings.web_root) {}

  // Counts a refused request of `peer` and logs it (rate-limited per kind).
  void faulted(request_fault f, const std::string& peer, std::string_view detail) {
    const auto i = static_cast<unsigned>(f);
    faults[i].fetch_add(1, std::memory_order_relaxed);
    const auto left_out = fault_logs[i].admit(fault_log::monotonic_now());
    if (!left_out) return;
    if (*left_out == 0)
      spdlog::warn("HTTP client {}: {} ({})", peer, to_string(f), detail);
    else
      spdlog::warn("HTTP client {}: {} ({}); {} more like it not logged", peer, to_string(f), detail,
                   *left_out);
  }

  // Counts the connection while the returned token lives.
  static std::shared_ptr<void> token(const std::shared_ptr<shared>& self) {
    self->connections.fetch_add(1);
    return std::shared_ptr<void>(nullptr, [self](void*) { self->connections.fetch_sub(1); });
  }
};

std::string_view to_string(request_fault f) {
  switch (f) {
    case request_fault::read_timeout:
      return "read_timeout";
    case request_fault::header_too_large:
      return "header_too_large";
    case request_fault::body_too_large:
      return "body_too_large";
    case request_fault::malformed:
      return "malformed";
  }
  return "unknown";
}

namespace {

std::string peer_address(const tcp::socket& socket) {
  beast::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  if (ec) return "(unknown peer)";
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

std::chrono::steady_clock::duration seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(s));
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

// One HTTP connection: one request at a time (pipelined requests wait in the bounded read
// buffer), each read under the read timeout and the parser's limits.
class http_session : public std::enable_shared_from_this<http_session> {
 public:
  http_session(tcp::socket&& socket, std::shared_ptr<server::shared> state)
      : stream_(std::move(socket)),
        state_(std::move(state)),
        token_(server::shared::token(state_)),
        peer_(peer_address(stream_.socket())) {}

  void run() {
    asio::dispatch(stream_.get_executor(),
                   beast::bind_front_handler(&http_session::do_read, shared_from_this()));
  }

 private:
  void do_read() {
    parser_.emplace();
    parser_->body_limit(state_->settings.max_body_bytes);
    parser_->header_limit(state_->settings.max_header_bytes);
    stream_.expires_after(seconds(state_->settings.read_timeout));
    beast_http::async_read(stream_, buffer_, *parser_,
                           beast::bind_front_handler(&http_session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec == beast_http::error::end_of_stream || ec == asio::error::connection_reset) return shutdown();
    if (ec == beast::error::timeout) {
      state_->timeouts.fetch_add(1);
      // A keep-alive connection that stays quiet is closed as usual; one that started a request
      // and did not finish it in time is a slow (or slowloris) client.
      if (parser_->got_some() || buffer_.size() > 0)
        state_->faulted(request_fault::read_timeout, peer_,
                        fmt::format("no whole request within {} s", state_->settings.read_timeout));
      else
        spdlog::debug("closing an idle HTTP connection of {} after {} s", peer_,
                      state_->settings.read_timeout);
      return shutdown();
    }
    if (ec) {
      state_->bad_requests.fetch_add(1);
      version_ = 11;
      head_ = false;
      keep_alive_ = false;
      if (ec == beast_http::error::body_limit) {
        state_->faulted(request_fault::body_too_large, peer_,
                        fmt::format("over {} bytes", state_->settings.max_body_bytes));
        return send(error_response(status::payload_too_large, "request body too large",
                                   fmt::format("the limit is {} bytes", state_->settings.max_body_bytes)));
      }
      if (ec == beast_http::error::header_limit) {
        state_->faulted(request_fault::header_too_large, peer_,
                        fmt::format("over {} bytes", state_->settings.max_header_bytes));
        return send(error_response(status::request_header_fields_too_large, "request header too large",
                                   fmt::format("the limit is {} bytes", state_->settings.max_header_bytes)));
      }
      if (ec == asio::error::operation_aborted || ec == asio::error::eof) return shutdown();
      state_->faulted(request_fault::malformed, peer_, ec.message());
      return send(error_response(status::bad_request, "malformed HTTP request", ec.message()));
    }
    handle(std::make_shared<request>(parser_->release()));
  }

  void handle(std::shared_ptr<request> req) {
    state_->requests.fetch_add(1);
    ++served_;
    version_ = req->version();
    head_ = req->method() == beast_http::verb::head;
    keep_alive_ = req->keep_alive() && served_ < state_->settings.max_requests_per_connection;

    const std::string_view target = req->target();
    const size_t q = target.find('?');
    request_context ctx;
    ctx.path = std::string(target.substr(0, q));
    ctx.query = q == std::string_view::npos ? "" : std::string(target.substr(q + 1));

    if (beast::websocket::is_upgrade(*req)) return upgrade(std::move(req), ctx);

    if (ctx.path.rfind("/api/", 0) == 0 || ctx.path == "/api" || ctx.path == "/metrics") {
      auto m = state_->routes->find(req->method_string(), ctx.path);
      if (!m.found) {
        if (m.allowed.empty())
          return send(error_response(status::not_found, "no such endpoint", ctx.path, version_));
        std::string allow;
        for (const auto& a : m.allowed) allow += (allow.empty() ? "" : ", ") + a;
        auto r = error_response(status::method_not_allowed, "method not allowed",
                                fmt::format("{} allows {}", ctx.path, allow), version_);
        r.set(beast_http::field::allow, allow);
        return send(std::move(r));
      }
      if (m.found->mutating && state_->settings.api_token) {
        const std::string_view auth = (*req)[beast_http::field::authorization];
        const std::string expected = "Bearer " + *state_->settings.api_token;
        if (!constant_time_equal(auth, expected)) {
          auto r = error_response(status::unauthorized, "missing or wrong API token",
                                  "send Authorization: Bearer <server.api_token>", version_);
          r.set(beast_http::field::www_authenticate, "Bearer realm=\"marionette\"");
          return send(std::move(r));
        }
      }
      if (!m.found->consumes.empty() && !req->body().empty()) {
        const std::string_view type = (*req)[beast_http::field::content_type];
        if (type.substr(0, type.find(';')) != m.found->consumes)
          return send(error_response(status::unsupported_media_type, "unsupported content type",
                                     fmt::format("send {}", m.found->consumes), version_));
      }
      ctx.params = std::move(m.params);
      ctx.req = std::move(req);
      auto self = shared_from_this();
      responder respond([self](response&& r) {
        if (self->state_->stopping) return;
        asio::dispatch(self->stream_.get_executor(),
                       [self, r = std::move(r)]() mutable { self->send(std::move(r)); });
      });
      try {
        m.found->handler(ctx, respond);
      } catch (const std::exception& e) {
        respond(error_response(status::internal_server_error, "internal error", e.what(), version_));
      }
      return;
    }

    if (req->method() != beast_http::verb::get && req->method() != beast_http::verb::head) {
      auto r = error_response(status::method_not_allowed, "method not allowed",
                              "static files allow GET, HEAD", version_);
      r.set(beast_http::field::allow, "GET, HEAD");
      return send(std::move(r));
    }
    send(state_->files.serve(*req, ctx.path));
  }

  void upgrade(std::shared_ptr<request> req, request_context& ctx) {
    ctx.req = req;
    if (ctx.path != "/ws")
      return send(error_response(status::not_found, "no WebSocket here", "use /ws", version_));
    const std::string name = ctx.query_param("pipeline").value_or(state_->default_hub);
    const auto it = state_->hubs.find(name);
    if (it == state_->hubs.end())
      return send(error_response(status::not_found, "no such pipeline", name, version_));
    unsigned topics = ws::default_topics;
    if (auto t = ctx.query_param("topics")) {
      std::string error;
      if (!ws::parse_topics(*t, topics, error))
        return send(error_response(status::bad_request, "invalid topics", error, version_));
    }
    stream_.expires_never();
    auto s = std::make_shared<ws::session>(stream_.release_socket(), *it->second, topics, token_);
    s->run(std::move(*req));
  }

  void send(response&& r) {
    r.version(version_);
    r.keep_alive(keep_alive_);
    r.set(beast_http::field::server, "marionette");
    if (head_ && !r.body().empty()) {
      // HEAD gets the headers of the GET, without its body.
      const auto length = r.body().size();
      r.body().clear();
      r.content_length(length);
    }
    const unsigned cls = r.result_int() / 100;
    if (cls < 6) state_->by_class[cls].fetch_add(1);
    out_ = std::make_shared<response>(std::move(r));
    stream_.expires_after(seconds(state_->settings.read_timeout));
    beast_http::async_write(stream_, *out_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->on_write(ec);
    });
  }

  void on_write(beast::error_code ec) {
    const bool keep = out_ && out_->keep_alive();
    out_.reset();
    if (ec || !keep) return shutdown();
    do_read();
  }

  void shutdown() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_{64 * 1024};
  std::optional<beast_http::request_parser<beast_http::string_body>> parser_;
  std::shared_ptr<server::shared> state_;
  std::shared_ptr<void> token_;
  std::string peer_;  // "address:port", for the log
  std::shared_ptr<response> out_;
  unsigned served_ = 0;
  unsigned version_ = 11;
  bool keep_alive_ = true;
  bool head_ = false;
};

}  // namespace

server::server(asio::io_context& ioc, config::server_settings settings, route_table routes,
               std::map<std::string, ws::hub*> hubs)
    : ioc_(ioc),
      state_(std::make_shared<shared>(std::move(settings))),
      routes_(std::move(routes)),
      acceptor_(asio::make_strand(ioc)),
      sweep_timer_(ioc) {
  state_->routes = &routes_;
  state_->hubs = std::move(hubs);
  state_->default_hub =
      state_->hubs.count("default") ? "default" : (state_->hubs.empty() ? "" : state_->hubs.begin()->first);
}

server::~server() = default;

void server::start() {
  const auto& s = state_->settings;
  beast::error_code ec;
  const auto address = asio::ip::make_address(s.bind, ec);
  if (ec) throw std::runtime_error(fmt::format("server.bind: \"{}\" is not an IP address", s.bind));
  const tcp::endpoint endpoint{address, s.port};
  acceptor_.open(endpoint.protocol(), ec);
  if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
  if (!ec) acceptor_.bind(endpoint, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot listen on {}:{}: {}", s.bind, s.port, ec.message()));
  port_ = acceptor_.local_endpoint().port();
  do_accept();
  schedule_sweep();
}

void server::stop_accepting() {
  asio::dispatch(acceptor_.get_executor(), [this] {
    beast::error_code ec;
    acceptor_.close(ec);
  });
  sweep_timer_.cancel();
}

void server::do_accept() {
  acceptor_.async_accept(asio::make_strand(ioc_), [this](beast::error_code ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
    if (!ec) {
      state_->accepted.fetch_add(1);
      if (state_->connections.load() >= state_->settings.max_connections) {
        state_->refused.fetch_add(1);
        static const char busy[] =
            "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nConnection: close\r\n"
            "Content-Length: 59\r\n\r\n{\"error\":\"too many connections\",\"detail\":\"try again later\"}";
        beast::error_code ignored;
        socket.non_blocking(true, ignored);
        socket.write_some(asio::buffer(busy, sizeof busy - 1), ignored);
        socket.close(ignored);
      } else {
        std::make_shared<http_session>(std::move(socket), state_)->run();
      }
    } else {
      spdlog::warn("accept failed: {}", ec.message());
    }
    do_accept();
  });
}

void server::schedule_sweep() {
  sweep_timer_.expires_after(std::chrono::milliseconds(250));
  sweep_timer_.async_wait([this](beast::error_code ec) {
    if (ec) return;
    const double now =
        std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    for (auto& [name, h] : state_->hubs) h->sweep(now);
    schedule_sweep();
  });
}

void server::shutdown() {
  state_->stopping = true;
  stop_accepting();
}

server_stats server::stats() const {
  server_stats s;
  s.connections = state_->connections.load();
  s.accepted = state_->accepted.load();
  s.refused_over_cap = state_->refused.load();
  s.requests = state_->requests.load();
  s.responses_2xx = state_->by_class[2].load();
  s.responses_3xx = state_->by_class[3].load();
  s.responses_4xx = state_->by_class[4].load();
  s.responses_5xx = state_->by_class[5].load();
  s.timeouts = state_->timeouts.load();
  s.bad_requests = state_->bad_requests.load();
  for (unsigned i = 0; i < request_fault_kinds; ++i) s.faults[i] = state_->faults[i].load();
  return s;
}

}  // namespace marionette::http
