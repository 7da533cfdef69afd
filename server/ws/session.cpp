#include "ws/session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/post.hpp>
#include <chrono>
#include <optional>

#include "ws/control_message.hpp"
#include "ws/frame.hpp"
#include "ws/hub.hpp"

namespace marionette::ws {

namespace beast = boost::beast;
namespace websocket = beast::websocket;

namespace {
std::string peer_of(const boost::asio::ip::tcp::socket& socket) {
  beast::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  if (ec) return "(unknown peer)";
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

// What a read or handshake error says about the client, if it is the client's fault.
std::optional<client_fault> fault_of(beast::error_code ec) {
  if (ec == websocket::error::message_too_big) return client_fault::message_too_big;
  if (ec == websocket::error::bad_frame_payload || ec == websocket::error::bad_close_payload)
    return client_fault::invalid_utf8;
  if (ec == websocket::condition::protocol_violation) return client_fault::protocol_violation;
  if (ec == websocket::condition::handshake_failed) return client_fault::handshake_failed;
  return std::nullopt;
}
}  // namespace

session::session(boost::asio::ip::tcp::socket&& socket, hub& owner, unsigned topics,
                 std::shared_ptr<void> token)
    : ws_(std::move(socket), owner.counters, owner.settings().queue_limit),
      hub_(owner),
      topics_(topics),
      token_(std::move(token)),
      refusal_timer_(ws_.get_executor()) {
  peer_ = peer_of(ws_.next_layer().socket());
}

session::~session() = default;

void session::run(http::request req) {
  ws_.next_layer().set_owner(weak_from_this());
  const std::string_view target = req.target();
  if (const size_t q = target.find('?'); q != std::string_view::npos) {
    http::request_context ctx;
    ctx.query = std::string(target.substr(q + 1));
    if (const auto e = ctx.query_param("encoding")) {
      std::string error;
      if (!parse_pose_encoding(*e, encoding_, error))
        return refuse(
            http::error_response(beast::http::status::bad_request, "invalid encoding", error, req.version()));
    }
  }
  const auto& s = hub_.settings();
  beast::error_code ignored;
  auto& socket = ws_.next_layer().socket();
  socket.set_option(boost::asio::socket_base::send_buffer_size(static_cast<int>(s.send_buffer)), ignored);
  socket.set_option(boost::asio::ip::tcp::no_delay(true), ignored);
  websocket::stream_base::timeout timeouts{};
  timeouts.handshake_timeout = std::chrono::seconds(10);
  timeouts.idle_timeout = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(s.idle_timeout));
  timeouts.keep_alive_pings = true;
  ws_.set_option(timeouts);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "marionette"); }));
  ws_.read_message_max(s.read_message_max);
  ws_.auto_fragment(false);
  ws_.async_accept(req, beast::bind_front_handler(&session::on_accept, shared_from_this()));
}

void session::refuse(http::response res) {
  res.keep_alive(false);
  res.set(beast::http::field::server, "marionette");
  refusal_ = std::make_shared<http::response>(std::move(res));
  refusal_timer_.expires_after(std::chrono::seconds(10));
  refusal_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (!ec) self->ws_.next_layer().close_on_strand();
  });
  beast::http::async_write(
      ws_.next_layer(), *refusal_, [self = shared_from_this()](beast::error_code, std::size_t) {
        self->refusal_timer_.cancel();
        beast::error_code ignored;
        self->ws_.next_layer().socket().shutdown(boost::asio::ip::tcp::socket::shutdown_send, ignored);
        self->refusal_.reset();
      });
}

void session::on_accept(beast::error_code ec) {
  if (ec) return finish(ec);
  joined_ = true;
  hub_.join(shared_from_this());
  do_read();
}

void session::do_read() {
  ws_.async_read(read_buffer_, beast::bind_front_handler(&session::on_read, shared_from_this()));
}

void session::on_read(beast::error_code ec, std::size_t) {
  if (ec) return finish(ec);
  const std::string text = beast::buffers_to_string(read_buffer_.data());
  read_buffer_.consume(read_buffer_.size());
  handle_control(text);
  do_read();
}

void session::handle_control(const std::string& text) {
  const control_parse_result parsed = parse_control_message(text);
  if (const auto* refused = std::get_if<control_refusal>(&parsed))
    return offer(make_frame(reply_text(*refused), false), false);
  const auto& command = std::get<control_command>(parsed);
  if (command.kind == control_kind::subscribe) {
    topics_ = command.topics;
    hub_.topics_changed(command.topics);
    // A pose still waiting from before would reach the client after the reply.
    if (!(command.topics & topic_bit(topic::pose))) ws_.next_layer().drop_pending_pose();
  }
  offer(make_frame(reply_text(command), false), false);
}

void session::offer(const frame_bytes& frame, bool is_pose) {
  // The hub read the topics before offering; a subscribe in between has the last word.
  if (is_pose && !(topics_ & topic_bit(topic::pose))) return;
  ws_.next_layer().offer(frame, is_pose);
}

double session::write_blocked_for(double now) const { return ws_.next_layer().blocked_for(now); }

void session::abort() { ws_.next_layer().close(); }

void session::close_going_away() {
  boost::asio::post(ws_.get_executor(), [self = shared_from_this()] {
    if (!self->ws_.is_open()) return;
    self->ws_.async_close(websocket::close_code::going_away, [self](beast::error_code) {});
  });
}

void session::finish(beast::error_code ec) {
  if (finished_.exchange(true)) return;
  ws_.next_layer().stop_writing();
  if (const auto fault = fault_of(ec))
    hub_.client_faulted(*fault, peer_, ec.message());
  else
    spdlog::debug("ws client {} left: {}", peer_, ec.message());
  if (joined_) hub_.leave(this);
}

}  // namespace marionette::ws
