// The sensor side of an end-to-end run: real recorded samples (the demo's csv) sent over one TCP
// connection to the daemon's sensor.tcp stage at a fixed rate, each with a fresh sensor time `t`
// so that a pose frame can be traced back to the sample that caused it.
// Thread-safety: send_block runs on one thread; sent_at and index_of may be called from any
// thread while it runs (the send times are atomics).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace marionette::e2e {

// Nanoseconds on the steady clock, the one both the sender and the clients read.
inline int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The times of one block of samples: t_k = t0 + k * dt, and when each was written to the socket.
class sample_block {
 public:
  sample_block(double t0, double dt, size_t count);
  double t0() const { return t0_; }
  double dt() const { return dt_; }
  size_t count() const { return count_; }
  double t_of(size_t k) const { return t0_ + static_cast<double>(k) * dt_; }
  // The k whose t_k is exactly `t` (the daemon prints t in its shortest exact form), if any.
  std::optional<size_t> index_of(double t) const;
  void mark_sent(size_t k, int64_t ns) { sent_[k].store(ns, std::memory_order_release); }
  int64_t sent_at(size_t k) const { return sent_[k].load(std::memory_order_acquire); }

 private:
  double t0_, dt_;
  size_t count_;
  std::unique_ptr<std::atomic<int64_t>[]> sent_;
};

class sensor_feed {
 public:
  // Loads the value columns of a csv recording (header line first); throws if it has none.
  explicit sensor_feed(const std::filesystem::path& csv);
  ~sensor_feed();
  sensor_feed(const sensor_feed&) = delete;
  sensor_feed& operator=(const sensor_feed&) = delete;
  // Connects to the sensor port (retrying for up to 10 s) and sends the header line.
  void connect(uint16_t port);
  // Sends every sample of `block`, sample k at start + k * dt on the steady clock.
  void send_block(sample_block& block);
  // The sensor time just after everything sent so far; the next block starts past it.
  double next_t() const { return next_t_; }

 private:
  void write_all(const std::string& text);

  std::string header_;
  std::vector<std::string> rows_;  // each row without its t column
  size_t next_row_ = 0;
  double next_t_ = 1.0;
  int fd_ = -1;
};

}  // namespace marionette::e2e
