// One WebSocket client of /ws. Beast does the handshake, the reads and the control frames on the
// session's strand; the stream frames the hub built once for everybody go to the socket through
// its one writer (ws/client_socket.hpp), at once when the socket takes them. What waits to be
// sent is bounded: the newest pose only (latest wins) plus a small queue of other messages
// (gestures, skeleton, replies). Clients may send control messages:
// {"type":"subscribe","topics":["pose","gesture"]} and {"type":"ping"}. With ?encoding=binary
// in the upgrade request's query, poses go out as binary messages (MPOS), the rest as text.
// Thread-safety: offer() and close calls from any thread; the rest on the strand.
#pragma once

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <memory>
#include <string>

#include "http/types.hpp"
#include "ws/client_socket.hpp"
#include "ws/encode.hpp"

namespace marionette::ws {

class hub;

class session : public std::enable_shared_from_this<session> {
 public:
  // `token` keeps the server's connection count while the session lives.
  session(boost::asio::ip::tcp::socket&& socket, hub& owner, unsigned topics, std::shared_ptr<void> token);
  ~session();

  // Reads ?encoding= from the upgrade request (an unknown one is answered 400), accepts the
  // upgrade, then joins the hub.
  void run(http::request req);

  unsigned topics() const { return topics_.load(); }
  // Set once in run(), before the session joins the hub.
  pose_encoding encoding() const { return encoding_; }
  // [any-thread] Queue a frame and write what the socket takes now; a pose replaces the pose
  // still waiting.
  void offer(const frame_bytes& frame, bool is_pose);
  // [any-thread] Seconds the current write has been blocked, 0 when none is in flight.
  double write_blocked_for(double now) const;
  // [any-thread] Close the socket at once (stalled client).
  void abort();
  // [any-thread] Send a close frame with "going away".
  void close_going_away();

 private:
  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void handle_control(const std::string& text);
  void finish(boost::beast::error_code ec);
  void refuse(http::response res);

  boost::beast::websocket::stream<client_socket> ws_;
  hub& hub_;
  std::string peer_;  // "address:port", for the log
  std::atomic<unsigned> topics_;
  std::shared_ptr<void> token_;
  pose_encoding encoding_ = pose_encoding::json;
  boost::beast::flat_buffer read_buffer_;
  std::shared_ptr<http::response> refusal_;  // kept alive while a refused upgrade is answered
  boost::asio::steady_timer refusal_timer_;  // a refused client gets 10 s to read the answer
  std::atomic<bool> joined_{false};
  std::atomic<bool> finished_{false};
};

}  // namespace marionette::ws
