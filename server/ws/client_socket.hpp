// The lowest layer of a /ws session: the client's TCP socket and the one writer every byte to it
// goes through. Stream frames are built once per message for all clients (ws/frame.hpp) and
// handed here as shared bytes; the writer tries a non-blocking send at once, on the caller's
// thread, and only a socket that would block waits on the session's strand. Beast's websocket
// stream sits on top for the handshake, reads and control frames: its writes (the 101 answer,
// pongs, pings, close) join the same ordered queue, so a frame is never cut by another.
//
// What waits is bounded as before: the frame being written, Beast's one control write, a queue of
// other messages (oldest dropped first) and the newest pose only (latest wins).
// Thread-safety: offer(), blocked_for() and close() from any thread; reads, Beast's writes and
// the teardown on the session's strand.
#pragma once

#include <atomic>
#include <boost/asio/any_completion_handler.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/websocket/teardown.hpp>
#include <deque>
#include <memory>
#include <mutex>
#include <string>

namespace marionette::ws {

// A complete WebSocket frame (header and payload), shared by every client it goes to.
using frame_bytes = std::shared_ptr<const std::string>;

// What a writer counts into its hub.
struct writer_counters {
  std::atomic<uint64_t> frames_sent{0};     // stream frames written whole
  std::atomic<uint64_t> poses_replaced{0};  // poses a slow client never got because a newer one came
  std::atomic<uint64_t> queue_dropped{0};   // other messages dropped from a full client queue
  std::atomic<uint64_t> direct_writes{0};   // frames written at once, on the offering thread
  std::atomic<uint64_t> waited_writes{0};   // frames that had to wait for the socket
};

class client_socket {
 public:
  using executor_type = boost::asio::ip::tcp::socket::executor_type;
  using write_handler = boost::asio::any_completion_handler<void(boost::system::error_code, std::size_t)>;

  client_socket(boost::asio::ip::tcp::socket&& socket, writer_counters& counters, std::size_t queue_limit);
  ~client_socket();

  // The session that owns this layer, kept alive by every wait this layer arms.
  void set_owner(std::weak_ptr<void> owner) { owner_ = std::move(owner); }

  executor_type get_executor() { return socket_.get_executor(); }
  boost::asio::ip::tcp::socket& socket() { return socket_; }

  // [any-thread] Queue a stream frame and write what the socket takes now. A pose replaces the
  // pose still waiting. Returns false once the socket is closed for writing.
  bool offer(frame_bytes frame, bool is_pose);
  // [any-thread] Drops the pose still waiting (the client unsubscribed from poses).
  void drop_pending_pose();
  // [any-thread] Seconds the socket has refused bytes that wait, 0 when nothing waits.
  double blocked_for(double now) const;
  // [any-thread] No byte is written from now on; waiting writes fail; the socket closes (on
  // the strand, where Beast uses it).
  void close();
  // [the strand] The same, at once.
  void close_on_strand();
  // [the strand] No byte is written from now on; the socket stays open (the closing handshake).
  void stop_writing();

  // Beast's AsyncReadStream and AsyncWriteStream (the session's strand).
  template <class MutableBuffers, class Handler>
  auto async_read_some(const MutableBuffers& buffers, Handler&& handler) {
    return socket_.async_read_some(buffers, std::forward<Handler>(handler));
  }
  template <class ConstBuffers, class Handler>
  auto async_write_some(const ConstBuffers& buffers, Handler&& handler) {
    return boost::asio::async_initiate<Handler, void(boost::system::error_code, std::size_t)>(
        [this](write_handler h, std::string bytes) { write_control(std::move(bytes), std::move(h)); },
        handler, boost::beast::buffers_to_string(buffers));
  }

 private:
  struct chunk {
    frame_bytes bytes;
    std::size_t done = 0;
    // Beast's write waiting for these bytes, if they are Beast's. Behind a pointer: Boost 1.81's
    // any_completion_handler cannot be move-assigned (its operator= copies itself forever).
    std::unique_ptr<write_handler> handler;
    bool waited = false;  // the socket refused some of it once
  };

  void write_control(std::string bytes, write_handler handler);
  // Writes queued chunks until the socket would block (then arms a wait) or nothing is left.
  void flush(std::unique_lock<std::mutex>& lock);
  bool take_next();
  void finish_current();
  void arm_wait();
  void complete(write_handler handler, boost::system::error_code ec, std::size_t n);
  void fail(std::unique_lock<std::mutex>& lock, boost::system::error_code ec);

  boost::asio::ip::tcp::socket socket_;
  writer_counters& counters_;
  const std::size_t queue_limit_;
  std::weak_ptr<void> owner_;

  mutable std::mutex mutex_;   // guards what follows, and every send on the socket
  chunk current_;              // the chunk being written (bytes empty: none)
  std::deque<chunk> control_;  // Beast's writes (at most one at a time)
  std::deque<frame_bytes> messages_;
  frame_bytes pose_;
  bool waiting_ = false;  // a wait for writability is armed
  bool closed_ = false;   // nothing is written any more
  bool closing_ = false;  // Beast's close frame is queued: no stream frame may follow it
  boost::system::error_code failure_;
  std::atomic<double> blocked_since_{0};
};

// Beast's customization points for a layer of its own: found by argument-dependent lookup.
void beast_close_socket(client_socket& s);
void teardown(boost::beast::role_type role, client_socket& s, boost::system::error_code& ec);
// The closing handshake's last step: Beast calls it once its close frame is written.
template <class Handler>
void async_teardown(boost::beast::role_type role, client_socket& s, Handler&& handler) {
  s.stop_writing();
  boost::beast::websocket::async_teardown(role, s.socket(), std::forward<Handler>(handler));
}

}  // namespace marionette::ws
