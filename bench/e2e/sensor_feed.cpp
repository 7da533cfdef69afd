#include "sensor_feed.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace marionette::e2e {

sample_block::sample_block(double t0, double dt, size_t count)
    : t0_(t0), dt_(dt), count_(count), sent_(new std::atomic<int64_t>[count]) {
  for (size_t k = 0; k < count; ++k) sent_[k].store(0, std::memory_order_relaxed);
}

std::optional<size_t> sample_block::index_of(double t) const {
  const double k = std::round((t - t0_) / dt_);
  if (!(k >= 0) || k >= static_cast<double>(count_)) return std::nullopt;
  const auto i = static_cast<size_t>(k);
  // Idle-timer frames carry other times; only the exact sample time counts.
  if (t_of(i) != t) return std::nullopt;
  return i;
}

sensor_feed::sensor_feed(const std::filesystem::path& csv) {
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    if (header_.empty()) {
      header_ = line;
      continue;
    }
    rows_.push_back(line.substr(comma + 1));
  }
  if (rows_.empty()) throw std::runtime_error("no samples in " + csv.string());
}

sensor_feed::~sensor_feed() {
  if (fd_ >= 0) ::close(fd_);
}

void sensor_feed::connect(uint16_t port) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  for (;;) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) break;
    ::close(fd_);
    fd_ = -1;
    if (std::chrono::steady_clock::now() > deadline)
      throw std::runtime_error(fmt::format("cannot connect to the sensor port {}", port));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const int one = 1;
  ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // one sample, one segment
  write_all(header_ + "\n");
}

void sensor_feed::write_all(const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::send(fd_, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error(std::string("sensor connection: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

void sensor_feed::send_block(sample_block& block) {
  const auto start = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration<double>(block.dt());
  for (size_t k = 0; k < block.count(); ++k) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                              period * static_cast<double>(k)));
    const std::string line = fmt::format("{},{}\n", block.t_of(k), rows_[next_row_]);
    next_row_ = (next_row_ + 1) % rows_.size();
    block.mark_sent(k, steady_ns());
    write_all(line);
  }
  next_t_ = block.t_of(block.count() - 1) + 1.0;
}

}  // namespace marionette::e2e
