#include "pose_clients.hpp"

#include <fmt/format.h>

#include <bit>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <future>
#include <string_view>

namespace marionette::e2e {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {
// How long a slow client waits between two reads: 10 frames' worth at 100 Hz.
constexpr auto slow_reader_pause = std::chrono::milliseconds(100);
// A stalled client's receive buffer: small, so that its backlog reaches the daemon quickly.
constexpr int stalled_receive_buffer = 4096;
}  // namespace

pose_client::pose_client(asio::io_context& ioc, client_behaviour behaviour, std::string target)
    : ws_(asio::make_strand(ioc)),
      pause_(ws_.get_executor()),
      behaviour_(behaviour),
      target_(std::move(target)) {}

void pose_client::start(uint16_t port) {
  const tcp::endpoint ep{asio::ip::make_address("127.0.0.1"), port};
  auto& socket = beast::get_lowest_layer(ws_).socket();
  beast::error_code ec;
  socket.open(tcp::v4(), ec);
  if (behaviour_ == client_behaviour::stops_reading)
    socket.set_option(asio::socket_base::receive_buffer_size(stalled_receive_buffer), ec);
  beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(30));
  beast::get_lowest_layer(ws_).async_connect(ep, [self = shared_from_this(), port](beast::error_code ec) {
    if (ec) return self->failed.store(true);
    beast::get_lowest_layer(self->ws_).expires_never();
    self->ws_.async_handshake(
        fmt::format("127.0.0.1:{}", port), self->target_, [self](beast::error_code ec2) {
          if (ec2) return self->failed.store(true);
          self->ws_.async_read(self->buffer_, [self](beast::error_code ec3, std::size_t) {
            if (ec3) return self->failed.store(true);
            self->buffer_.consume(self->buffer_.size());
            self->ready = true;  // the skeleton
            if (self->behaviour_ != client_behaviour::stops_reading) self->read_next();
          });
        });
  });
}

void pose_client::measure(std::shared_ptr<const sample_block> block) {
  asio::post(ws_.get_executor(), [self = shared_from_this(), block = std::move(block)]() mutable {
    self->block_ = std::move(block);
    self->last_index_ = -1;
  });
}

void pose_client::read_next() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) return;  // closed at the end of the round, or by the daemon
    self->on_frame(steady_ns());
    self->buffer_.consume(self->buffer_.size());
    if (self->behaviour_ == client_behaviour::reads_slowly) {
      self->pause_.expires_after(slow_reader_pause);
      self->pause_.async_wait([self](beast::error_code ec2) {
        if (!ec2) self->read_next();
      });
    } else {
      self->read_next();
    }
  });
}

void pose_client::on_frame(int64_t now_ns) {
  frames.fetch_add(1, std::memory_order_relaxed);
  if (!block_) return;
  const std::string_view text(static_cast<const char*>(buffer_.data().data()), buffer_.size());
  double t = 0;
  if (text.rfind("MPOS", 0) == 0 && text.size() >= 24) {
    // Binary poses (api/marionette/pose_codec.hpp): t is the little-endian f64 at offset 16.
    static_assert(std::endian::native == std::endian::little);
    std::memcpy(&t, text.data() + 16, sizeof t);
  } else {
    // JSON pose frames begin {"type":"pose","seq":N,"t":T; only t is needed.
    if (text.rfind(R"({"type":"pose")", 0) != 0) return;
    const size_t at = text.find(R"("t":)");
    if (at == std::string_view::npos) return;
    const std::string number(text.substr(at + 4, 32));
    t = std::strtod(number.c_str(), nullptr);
  }
  const auto k = block_->index_of(t);
  if (!k || static_cast<int64_t>(*k) <= last_index_) return;
  const int64_t sent = block_->sent_at(*k);
  if (sent == 0) return;
  last_index_ = static_cast<int64_t>(*k);
  latencies_us.push_back(static_cast<float>(static_cast<double>(now_ns - sent) / 1000.0));
}

std::vector<float> pose_client::take_latencies() {
  std::promise<std::vector<float>> done;
  auto result = done.get_future();
  asio::post(ws_.get_executor(), [self = shared_from_this(), &done] {
    std::vector<float> v;
    v.swap(self->latencies_us);
    done.set_value(std::move(v));
  });
  return result.get();
}

void pose_client::close() {
  asio::post(ws_.get_executor(), [self = shared_from_this()] {
    beast::error_code ignored;
    self->pause_.cancel();
    beast::get_lowest_layer(self->ws_).socket().close(ignored);
  });
}

churn_driver::churn_driver(asio::io_context& ioc, uint16_t port, int parallel)
    : ioc_(ioc), port_(port), parallel_(parallel) {}

void churn_driver::start() {
  for (int i = 0; i < parallel_; ++i) cycle();
}

// One connection's life: connect, handshake, read the skeleton, close cleanly; then the next.
void churn_driver::cycle() {
  if (stopping_->load()) return;
  struct connection {
    explicit connection(asio::io_context& ioc) : ws(asio::make_strand(ioc)), retry(ws.get_executor()) {}
    websocket::stream<beast::tcp_stream> ws;
    asio::steady_timer retry;
    beast::flat_buffer buffer;
  };
  auto c = std::make_shared<connection>(ioc_);
  auto next = [this, c](bool ok) {
    if (ok) cycles_->fetch_add(1);
    // After a failure wait a little, so a refusing daemon is not spun against.
    c->retry.expires_after(std::chrono::milliseconds(ok ? 0 : 20));
    c->retry.async_wait([this, c](beast::error_code) { cycle(); });
  };
  beast::get_lowest_layer(c->ws).expires_after(std::chrono::seconds(10));
  beast::get_lowest_layer(c->ws).async_connect(
      tcp::endpoint{asio::ip::make_address("127.0.0.1"), port_}, [this, c, next](beast::error_code ec) {
        if (ec) return next(false);
        c->ws.async_handshake(fmt::format("127.0.0.1:{}", port_), "/ws?topics=pose",
                              [c, next](beast::error_code ec2) {
                                if (ec2) return next(false);
                                c->ws.async_read(c->buffer, [c, next](beast::error_code ec3, std::size_t) {
                                  if (ec3) return next(false);
                                  c->ws.async_close(websocket::close_code::normal,
                                                    [c, next](beast::error_code ec4) { next(!ec4); });
                                });
                              });
      });
}

}  // namespace marionette::e2e
