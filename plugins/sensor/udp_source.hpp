// sensor.udp: samples from UDP datagrams sent to `listen`.
#pragma once

#include "sensor/source_stage.hpp"

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/steady_timer.hpp>

#include <atomic>
#include <memory>
#include <vector>

namespace marionette::sensor {

// Each datagram holds whole lines (csv, json; the datagram's end ends its last line) or whole
// frames (binary). One parser for all senders: one sensor per port. Socket work runs on the
// stage's I/O thread; start/stop on the main thread.
class udp_source final : public source_stage {
 public:
  static constexpr sdk::stage_info info{
      "sensor.udp",
      MAR_KIND_SENSOR,
      "1.0.0",
      "IMU samples from UDP datagrams",
      R"({"type": "object", "additionalProperties": false, "required": ["listen"], "properties": {)"
      R"("listen": {"type": "string", "description": "host:port to receive datagrams on"},)"
      R"("timeout_s": {"type": "number", "exclusiveMinimum": 0, "default": 1, "description": "the connected gauge drops to 0 after this long without a datagram, s"},)" MARIONETTE_SENSOR_COMMON_PROPERTIES
      "}}",
      0,
      MAR_MASK(MAR_MSG_IMU)};

  udp_source(sdk::host_ref host, const nlohmann::json& params);
  ~udp_source() override;

  void start() override;
  void stop() override;

  uint16_t local_port() const { return local_port_.load(); }

 private:
  void do_receive();
  void arm_timeout();

  std::string listen_;
  double timeout_;
  std::atomic<uint16_t> local_port_{0};
  io_thread io_;
  boost::asio::ip::udp::socket socket_;
  boost::asio::steady_timer timer_;
  boost::asio::ip::udp::endpoint sender_;
  std::unique_ptr<sample_parser> parser_;
  std::vector<char> buffer_;
  bool receiving_ = false;
};

}  // namespace marionette::sensor
