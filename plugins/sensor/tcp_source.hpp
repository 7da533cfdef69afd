// sensor.tcp: samples from a TCP stream, either a sensor that connects in (`listen`) or a
// sensor's server this stage connects to (`connect`, reconnecting with exponential backoff).
#pragma once

#include "sensor/source_stage.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <memory>

namespace marionette::sensor {

// One sensor at a time. In listen mode a new connection is refused while the current one streams
// ("connections_refused"): a stranger cannot take the sensor's place. It replaces the current one
// only once that has sent nothing for replace_silent_s (a sensor that lost Wi-Fi reconnects
// before its old socket times out). A connection whose first bytes are an HTTP request line (a
// web page posting to the port) is closed and counted as dropped "http_request": its headers
// and body are never read as samples. A connection silent for timeout_s is closed (counted in
// "timeouts"); in connect mode the stage then reconnects. All socket work runs on the stage's
// I/O thread; start/stop on the main thread.
class tcp_source final : public source_stage {
 public:
  static constexpr sdk::stage_info info{
      "sensor.tcp",
      MAR_KIND_SENSOR,
      "1.0.0",
      "IMU samples over TCP: listen for a sensor or connect to one",
      R"({"type": "object", "additionalProperties": false, "properties": {)"
      R"("listen": {"type": "string", "default": "", "description": "host:port to accept a sensor on"},)"
      R"("connect": {"type": "string", "default": "", "description": "host:port of a sensor's server to connect to"},)"
      R"("timeout_s": {"type": "number", "minimum": 0, "default": 5, "description": "close a connection silent for this long, s; 0 = never"},)"
      R"("replace_silent_s": {"type": "number", "minimum": 0, "default": 1, "description": "listen: a new connection replaces the current one only when that one has sent nothing for this long, s (0: always); otherwise it is refused"},)"
      R"("reconnect_min_s": {"type": "number", "exclusiveMinimum": 0, "default": 0.1, "description": "first reconnect delay, s"},)"
      R"("reconnect_max_s": {"type": "number", "exclusiveMinimum": 0, "default": 5, "description": "reconnect delay cap, s; the delay doubles up to it"},)" MARIONETTE_SENSOR_COMMON_PROPERTIES
      "}}",
      0,
      MAR_MASK(MAR_MSG_IMU)};

  tcp_source(sdk::host_ref host, const nlohmann::json& params);
  ~tcp_source() override;

  void start() override;
  void stop() override;

  // The port actually listened on (useful with port 0); 0 in connect mode or before start.
  uint16_t local_port() const { return local_port_.load(); }

 private:
  void do_accept();
  void do_connect();
  void schedule_reconnect();
  void begin_session(boost::asio::ip::tcp::socket socket);
  void do_read(uint64_t session);
  // While a connection's first bytes could still begin an HTTP request line: true when they do
  // (the connection is then closed), false when they cannot (they are parsed as samples).
  enum class opening { undecided, http, sensor };
  opening classify_opening(std::string_view bytes);
  void arm_idle_timer(uint64_t session);
  void end_session(uint64_t session);

  std::string listen_;
  std::string connect_;
  double reconnect_min_;
  double reconnect_max_;
  double timeout_;
  double replace_silent_;
  double backoff_ = 0.0;
  std::atomic<uint16_t> local_port_{0};

  io_thread io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::ip::tcp::socket socket_;
  boost::asio::steady_timer timer_;       // reconnect backoff
  boost::asio::steady_timer idle_timer_;  // closes a silent connection (a board that lost Wi-Fi)
  // When the current connection last delivered bytes. The idle timer checks it when it fires
  // instead of being re-armed by every read, which would cancel and queue a wait per read.
  std::chrono::steady_clock::time_point last_read_;
  uint64_t session_ = 0;  // bumped per connection, so stale handlers of a replaced one are ignored
  std::unique_ptr<sample_parser> parser_;
  std::array<char, 4096> buffer_{};
  std::string opening_;    // the first bytes of the connection, while it is undecided
  bool deciding_ = false;  // the opening is not classified yet
  bool refusal_logged_ = false;
};

}  // namespace marionette::sensor
