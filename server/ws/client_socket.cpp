#include "ws/client_socket.hpp"

#include <sys/socket.h>

#include <boost/beast/websocket/teardown.hpp>
#include <cerrno>
#include <chrono>

namespace marionette::ws {

namespace asio = boost::asio;
using boost::system::error_code;

namespace {
double monotonic_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// A server frame's first byte is FIN and the opcode; 8 is close (RFC 6455, 5.2). Beast sends a
// close frame whole, and the handshake's answer before it starts with a letter.
bool is_close_frame(const std::string& bytes) {
  return !bytes.empty() && static_cast<unsigned char>(bytes[0]) == 0x88;
}
}  // namespace

client_socket::client_socket(asio::ip::tcp::socket&& socket, writer_counters& counters,
                             std::size_t queue_limit)
    : socket_(std::move(socket)), counters_(counters), queue_limit_(queue_limit) {}

client_socket::~client_socket() = default;

bool client_socket::offer(frame_bytes frame, bool is_pose) {
  std::unique_lock lock(mutex_);
  if (closed_ || closing_) return false;
  if (is_pose) {
    if (pose_) counters_.poses_replaced.fetch_add(1, std::memory_order_relaxed);
    pose_ = std::move(frame);
  } else {
    if (messages_.size() >= queue_limit_) {
      messages_.pop_front();
      counters_.queue_dropped.fetch_add(1, std::memory_order_relaxed);
    }
    messages_.push_back(std::move(frame));
  }
  if (!waiting_) flush(lock);
  return true;
}

void client_socket::drop_pending_pose() {
  std::lock_guard lock(mutex_);
  pose_.reset();
}

double client_socket::blocked_for(double now) const {
  const double since = blocked_since_.load();
  return since > 0 ? now - since : 0;
}

void client_socket::write_control(std::string bytes, write_handler handler) {
  std::unique_lock lock(mutex_);
  if (closed_) {
    complete(std::move(handler), failure_ ? failure_ : asio::error::broken_pipe, 0);
    return;
  }
  if (is_close_frame(bytes)) {
    // Nothing may follow a close frame: the stream frames still waiting are dropped.
    closing_ = true;
    messages_.clear();
    pose_.reset();
  }
  chunk c;
  c.bytes = std::make_shared<const std::string>(std::move(bytes));
  c.handler = std::make_unique<write_handler>(std::move(handler));
  control_.push_back(std::move(c));
  if (!waiting_) flush(lock);
}

bool client_socket::take_next() {
  if (!control_.empty()) {
    current_ = std::move(control_.front());
    control_.pop_front();
  } else if (!messages_.empty()) {
    current_ = chunk{};
    current_.bytes = std::move(messages_.front());
    messages_.pop_front();
  } else if (pose_) {
    current_ = chunk{};
    current_.bytes = std::move(pose_);
    pose_.reset();
  } else {
    return false;
  }
  return true;
}

void client_socket::finish_current() {
  if (current_.handler)
    complete(std::move(*current_.handler), {}, current_.bytes->size());
  else {
    counters_.frames_sent.fetch_add(1, std::memory_order_relaxed);
    (current_.waited ? counters_.waited_writes : counters_.direct_writes)
        .fetch_add(1, std::memory_order_relaxed);
  }
  current_ = chunk{};
}

void client_socket::flush(std::unique_lock<std::mutex>& lock) {
  for (;;) {
    if (!current_.bytes && !take_next()) {
      blocked_since_ = 0;
      return;
    }
    const std::string& b = *current_.bytes;
    const ssize_t n = ::send(socket_.native_handle(), b.data() + current_.done, b.size() - current_.done,
                             MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n > 0) {
      current_.done += static_cast<std::size_t>(n);
      if (current_.done == b.size()) finish_current();
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      if (blocked_since_.load() == 0) blocked_since_ = monotonic_now();
      return arm_wait();
    }
    return fail(lock, error_code(n < 0 ? errno : EPIPE, boost::system::system_category()));
  }
}

// Asio's own write (speculative, then queued with the reactor under one lock) waits for the
// socket: a bare wait for writability could miss the edge that came between our try and the wait.
void client_socket::arm_wait() {
  waiting_ = true;
  current_.waited = true;
  auto owner = owner_.lock();
  if (!owner) return;  // the session is going: nothing will be written any more
  asio::post(socket_.get_executor(), [this, owner] {
    std::unique_lock lock(mutex_);
    if (closed_ || !current_.bytes) {
      waiting_ = false;
      return;
    }
    const frame_bytes bytes = current_.bytes;
    const std::size_t done = current_.done;
    lock.unlock();
    socket_.async_write_some(asio::buffer(bytes->data() + done, bytes->size() - done),
                             [this, owner, bytes](error_code ec, std::size_t n) {
                               std::unique_lock lock(mutex_);
                               waiting_ = false;
                               if (closed_) return;
                               if (ec) return fail(lock, ec);
                               current_.done += n;
                               if (current_.done == current_.bytes->size()) finish_current();
                               flush(lock);
                             });
  });
}

void client_socket::complete(write_handler handler, error_code ec, std::size_t n) {
  // Held by a pointer: Boost 1.81's any_completion_handler looks copyable to Asio, whose copy
  // would recurse.
  auto h = std::make_unique<write_handler>(std::move(handler));
  asio::post(socket_.get_executor(), [h = std::move(h), ec, n]() mutable { std::move (*h)(ec, n); });
}

void client_socket::fail(std::unique_lock<std::mutex>&, error_code ec) {
  closed_ = true;
  failure_ = ec;
  if (current_.handler) complete(std::move(*current_.handler), ec, 0);
  for (auto& c : control_)
    if (c.handler) complete(std::move(*c.handler), ec, 0);
  current_ = chunk{};
  control_.clear();
  messages_.clear();
  pose_.reset();
  blocked_since_ = 0;
  // The peer is gone or broken: closing ends the session's read too.
  if (auto owner = owner_.lock())
    asio::post(socket_.get_executor(), [this, owner] {
      error_code ignored;
      socket_.close(ignored);
    });
}

void client_socket::close() {
  auto owner = owner_.lock();
  {
    std::unique_lock lock(mutex_);
    if (!closed_) fail(lock, asio::error::operation_aborted);
  }
  if (!owner) close_on_strand();
}

void client_socket::close_on_strand() {
  {
    std::unique_lock lock(mutex_);
    if (!closed_) fail(lock, asio::error::operation_aborted);
  }
  error_code ignored;
  socket_.close(ignored);
}

void client_socket::stop_writing() {
  // Beast tears down after its last write completed: what is left is stream frames, and none
  // may follow the close frame.
  std::lock_guard lock(mutex_);
  closed_ = true;
  messages_.clear();
  pose_.reset();
  current_ = chunk{};
  blocked_since_ = 0;
}

void beast_close_socket(client_socket& s) { s.close_on_strand(); }

void teardown(boost::beast::role_type role, client_socket& s, error_code& ec) {
  s.stop_writing();
  boost::beast::websocket::teardown(role, s.socket(), ec);
}

}  // namespace marionette::ws
