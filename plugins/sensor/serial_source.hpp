// sensor.serial: samples from a serial port (USB CDC, UART, Bluetooth SPP), reopened when the
// device comes back after being unplugged.
#pragma once

#include "sensor/source_stage.hpp"

#include <boost/asio/serial_port.hpp>
#include <boost/asio/steady_timer.hpp>

#include <array>
#include <chrono>
#include <memory>

namespace marionette::sensor {

// Opens `device` at `baud`, 8N1, no flow control, raw. When the port cannot be opened (not
// plugged in yet) or fails while reading (unplugged), it retries every reopen_s seconds. A
// missing device at start is not an error. A read does not always fail when a device goes away
// (another process may still hold the other end open, a driver may keep the node silent), so
// while open it also checks every reopen_s that the path still names the device it opened.
// Port work runs on the stage's I/O thread.
class serial_source final : public source_stage {
 public:
  static constexpr sdk::stage_info info{
      "sensor.serial",
      MAR_KIND_SENSOR,
      "1.0.0",
      "IMU samples from a serial port",
      R"({"type": "object", "additionalProperties": false, "required": ["device"], "properties": {)"
      R"("device": {"type": "string", "minLength": 1, "description": "serial device, e.g. /dev/ttyACM0 or /dev/serial/by-id/..."},)"
      R"("baud": {"type": "integer", "minimum": 50, "maximum": 4000000, "default": 115200, "description": "baud rate"},)"
      R"("reopen_s": {"type": "number", "exclusiveMinimum": 0, "default": 0.5, "description": "delay between attempts to open the device again, s"},)" MARIONETTE_SENSOR_COMMON_PROPERTIES
      "}}",
      0,
      MAR_MASK(MAR_MSG_IMU)};

  serial_source(sdk::host_ref host, const nlohmann::json& params);
  ~serial_source() override;

  void start() override;
  void stop() override;

 private:
  void try_open();
  void schedule_open();
  void do_read();
  void watch_device();
  bool device_still_there() const;
  void close_port(const std::string& why);

  std::string device_;
  unsigned baud_;
  double reopen_;
  io_thread io_;
  boost::asio::serial_port port_;
  boost::asio::steady_timer timer_;
  boost::asio::steady_timer watch_timer_;
  unsigned long opened_rdev_ = 0;  // the device number of the open port, to tell a new node apart
  std::unique_ptr<sample_parser> parser_;
  std::array<char, 4096> buffer_{};
  bool warned_ = false;
};

}  // namespace marionette::sensor
