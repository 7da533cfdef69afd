// WebSocket clients of an end-to-end run, all on one io_context in the tool's process (Beast,
// async): readers that time every pose frame against the send time of its sample, and the
// misbehaving clients of the isolation runs (one that stops reading, one that reads slowly, and
// clients that connect and disconnect in a loop).
// Thread-safety: each client runs on its io_context's thread(s) through its own strand; the
// atomics may be read from any thread, the latencies only after the io_context has stopped.
#pragma once

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <memory>
#include <string>
#include <vector>

#include "sensor_feed.hpp"

namespace marionette::e2e {

enum class client_behaviour { reads, stops_reading, reads_slowly };

class pose_client : public std::enable_shared_from_this<pose_client> {
 public:
  pose_client(boost::asio::io_context& ioc, client_behaviour behaviour, std::string target);
  void start(uint16_t port);
  // The block whose samples are being timed; null between blocks (frames are then only drained).
  void measure(std::shared_ptr<const sample_block> block);
  void close();
  // [any thread but the client's] Hands over the latencies timed so far (through the strand).
  std::vector<float> take_latencies();

  std::atomic<bool> ready{false};  // the skeleton arrived
  std::atomic<bool> failed{false};
  std::atomic<uint64_t> frames{0};  // every message read
  // Microseconds from sample sent to pose received, one per sample of the block (first frame
  // carrying its t); read after the io_context stopped.
  std::vector<float> latencies_us;

 private:
  void on_frame(int64_t now_ns);
  void read_next();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::asio::steady_timer pause_;
  client_behaviour behaviour_;
  std::string target_;
  boost::beast::flat_buffer buffer_;
  std::shared_ptr<const sample_block> block_;  // on the strand only
  int64_t last_index_ = -1;                    // the last sample timed, on the strand
};

// Keeps `parallel` clients connecting, reading the skeleton and closing again, until stopped.
class churn_driver {
 public:
  churn_driver(boost::asio::io_context& ioc, uint16_t port, int parallel);
  void start();
  void stop() { stopping_->store(true); }
  uint64_t cycles() const { return cycles_->load(); }

 private:
  void cycle();

  boost::asio::io_context& ioc_;
  uint16_t port_;
  int parallel_;
  std::shared_ptr<std::atomic<bool>> stopping_ = std::make_shared<std::atomic<bool>>(false);
  std::shared_ptr<std::atomic<uint64_t>> cycles_ = std::make_shared<std::atomic<uint64_t>>(0);
};

}  // namespace marionette::e2e
