// Fan-out benchmark: connects N WebSocket clients to a running daemon's /ws and counts the pose
// frames each receives over a window, first with one client (the baseline), then with N, in the
// same run. Prints per-client delivery, the share of frames delivered (from the frames' seq
// range) and the N-client rate as a ratio of the baseline.
//
//   ws_fanout --port 8080 --clients 100 --seconds 5
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;

namespace {

// One client: reads frames as fast as they come and counts poses and their seq range.
class client : public std::enable_shared_from_this<client> {
 public:
  explicit client(asio::io_context& ioc) : ws_(asio::make_strand(ioc)) {}

  void start(const tcp::endpoint& ep) {
    beast::get_lowest_layer(ws_).async_connect(ep, [self = shared_from_this(), ep](beast::error_code ec) {
      if (ec) return self->fail(ec);
      self->ws_.async_handshake(fmt::format("127.0.0.1:{}", ep.port()), "/ws?topics=pose",
                                [self](beast::error_code ec2) {
                                  if (ec2) return self->fail(ec2);
                                  self->connected = true;
                                  self->read();
                                });
    });
  }
  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      if (ec) return self->fail(ec);
      if (self->counting) {
        const std::string_view text(static_cast<const char*>(self->buffer_.data().data()),
                                    self->buffer_.size());
        // Cheap parse: the seq follows "seq": in every pose frame.
        const size_t at = text.find("\"seq\":");
        if (at != std::string_view::npos) {
          const uint64_t seq = std::strtoull(text.data() + at + 6, nullptr, 10);
          if (self->first_seq == 0) self->first_seq = seq;
          self->last_seq = seq;
          ++self->frames;
        }
      }
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }
  void close() {
    asio::post(ws_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).close();
    });
  }
  void fail(beast::error_code ec) {
    if (!failed.exchange(true) && ec != asio::error::operation_aborted && connected) error = ec.message();
  }

  std::atomic<bool> connected{false}, counting{false}, failed{false};
  std::atomic<uint64_t> frames{0}, first_seq{0}, last_seq{0};
  std::string error;

 private:
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
};

struct round_result {
  double per_client_fps = 0, share = 0, cpu_s = 0;
  size_t connected = 0;
};

double process_cpu_seconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

round_result run_round(uint16_t port, int n, double seconds, int threads) {
  asio::io_context ioc;
  auto guard = asio::make_work_guard(ioc);
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back([&] { ioc.run(); });
  const tcp::endpoint ep{asio::ip::make_address("127.0.0.1"), port};
  std::vector<std::shared_ptr<client>> clients;
  for (int i = 0; i < n; ++i) {
    clients.push_back(std::make_shared<client>(ioc));
    clients.back()->start(ep);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  size_t connected = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    connected = 0;
    for (auto& c : clients) connected += c->connected ? 1 : 0;
    if (connected == clients.size()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // past the skeleton and warm-up
  const double cpu0 = process_cpu_seconds();
  for (auto& c : clients) c->counting = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  for (auto& c : clients) c->counting = false;
  const double cpu1 = process_cpu_seconds();
  round_result r;
  r.connected = connected;
  uint64_t frames = 0, expected = 0;
  for (auto& c : clients) {
    frames += c->frames;
    if (c->last_seq >= c->first_seq && c->first_seq) expected += c->last_seq - c->first_seq + 1;
  }
  r.per_client_fps = static_cast<double>(frames) / seconds / std::max<size_t>(connected, 1);
  r.share = expected ? static_cast<double>(frames) / static_cast<double>(expected) : 0;
  r.cpu_s = cpu1 - cpu0;
  for (auto& c : clients) c->close();
  guard.reset();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ioc.stop();
  for (auto& t : pool) t.join();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"WebSocket fan-out benchmark against a running marionette daemon"};
  uint16_t port = 8080;
  int n = 100;
  double seconds = 5;
  int threads = 2;
  bool json = false;
  app.add_option("--port", port, "The daemon's port")->capture_default_str();
  app.add_option("--clients", n, "Clients in the measured round")->capture_default_str();
  app.add_option("--seconds", seconds, "Length of each round")->capture_default_str();
  app.add_option("--threads", threads, "Client I/O threads")->capture_default_str();
  app.add_flag("--json", json, "One JSON object on stdout");
  CLI11_PARSE(app, argc, argv);

  const round_result base = run_round(port, 1, seconds, 1);
  const round_result many = run_round(port, n, seconds, threads);
  const double ratio = base.per_client_fps > 0 ? many.per_client_fps / base.per_client_fps : 0;
  if (json) {
    std::printf("%s\n",
                nlohmann::json{{"baseline_clients", 1},
                               {"baseline_fps_per_client", base.per_client_fps},
                               {"clients", n},
                               {"connected", many.connected},
                               {"fps_per_client", many.per_client_fps},
                               {"total_fps", many.per_client_fps * static_cast<double>(many.connected)},
                               {"share_delivered", many.share},
                               {"ratio_to_baseline", ratio},
                               {"client_cpu_s_per_s", many.cpu_s / seconds}}
                    .dump()
                    .c_str());
  } else {
    fmt::print("baseline: 1 client, {:.1f} poses/s, {:.1f}% delivered\n", base.per_client_fps,
               base.share * 100);
    fmt::print("{} clients ({} connected): {:.1f} poses/s each, {:.0f} poses/s in all, {:.1f}% delivered\n",
               n, many.connected, many.per_client_fps,
               many.per_client_fps * static_cast<double>(many.connected), many.share * 100);
    fmt::print("per-client rate with {} clients / with 1: {:.3f}; client CPU {:.2f} s per s\n", n, ratio,
               many.cpu_s / seconds);
  }
  return 0;
}
