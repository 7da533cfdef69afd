// The real sensor modules in the real daemon: TCP listen and connect (with reconnection), UDP
// datagrams, a serial device through a pseudo-terminal, replay at
// real time, at a speed factor and as fast as possible, and the drop counters per reason in
// GET /api/pipeline and /metrics after a mix of good lines and garbage.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace sensor_chain_test {

json sensor_only(const std::string& stage, const json& params) {
  return plugin_config(json::array({{{"id", "sensor"}, {"stage", stage}, {"params", params}}}));
}

// A csv line of the default layout t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons at rest (z up).
std::string rest_line(double t, int buttons = 0) {
  char line[160];
  std::snprintf(line, sizeof line, "%.3f,0.01,-0.02,0.03,0.1,0.2,9.8,20,0,-40,%d", t, buttons);
  return line;
}

// A descriptor the daemon, forked later, must not inherit (it would keep a closed server or an
// unplugged device alive).
void no_inherit(int fd) { ::fcntl(fd, F_SETFD, FD_CLOEXEC); }

void write_all(tcp::socket& s, const std::string& text) { asio::write(s, asio::buffer(text)); }

// Waits until the stage's value `name` reaches `at_least`; returns the last value seen.
double wait_value(uint16_t port, const std::string& name, double at_least,
                  std::chrono::milliseconds within = 20000ms) {
  double v = 0;
  eventually(
      [&] {
        v = stage_value(pipeline_stage(port, "sensor"), name);
        return v >= at_least;
      },
      within);
  return v;
}

// One end of a pseudo-terminal pair, reachable at a stable path (like /dev/serial/by-id/...).
class pseudo_serial {
 public:
  explicit pseudo_serial(const std::filesystem::path& link) : link_(link) {
    if (::openpty(&master_, &slave_, nullptr, nullptr, nullptr) != 0)
      throw std::runtime_error("openpty failed");
    termios raw{};
    ::tcgetattr(slave_, &raw);
    ::cfmakeraw(&raw);
    ::tcsetattr(slave_, TCSANOW, &raw);
    std::filesystem::remove(link_);
    std::filesystem::create_symlink(::ttyname(slave_), link_);
  }
  // Unplugged: the path goes away and the reader sees the hang-up.
  ~pseudo_serial() {
    std::filesystem::remove(link_);
    ::close(master_);
    ::close(slave_);
  }
  void write(const std::string& text) {
    size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(master_, text.data() + done, text.size() - done);
      if (n <= 0) throw std::runtime_error("pty write failed");
      done += static_cast<size_t>(n);
    }
  }

 private:
  std::filesystem::path link_;
  int master_ = -1, slave_ = -1;
};

}  // namespace sensor_chain_test

using namespace sensor_chain_test;

TEST(SensorChain, TcpListenCountsEveryDropReasonExactly) {
  daemon_process d(sensor_only("sensor.tcp", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}));
  const uint16_t sensor_port = logged_sensor_port(d);
  ws_client ws(d.port(), "/ws?topics=imu");
  ASSERT_TRUE(ws.read_json(10s));  // the skeleton message

  asio::io_context ioc;
  tcp::socket s(ioc);
  s.connect({asio::ip::make_address("127.0.0.1"), sensor_port});
  std::string text = "t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons\n";
  text += "0.010,0.5,-1.25,0,0,0,9.75,20,0,-40,1\n";  // the first good sample, checked on /ws
  for (int i = 2; i <= 20; ++i) {
    text += rest_line(0.01 * i) + "\n";
    switch (i) {  // garbage in between the good lines, every reason
      case 3:
        text += "0.031,abc,0,0,0,0,9.8,20,0,-40,0\n";
        break;  // malformed
      case 5:
        text += "0.051,0,0\n";
        break;  // malformed
      case 7:
        text += "0.071,nan,0,0,0,0,9.8,20,0,-40,0\n";
        break;  // not_finite
      case 9:
        text += "0.091,0,0,0,inf,0,9.8,20,0,-40,0\n";
        break;  // not_finite
      case 11:
        text += "0.111,40,0,0,0,0,9.8,20,0,-40,0\n";
        break;  // out_of_range: 2292 deg/s
      case 13:
        text += "0.001,0,0,0,0,0,9.8,20,0,-40,0\n";
        break;  // time_backwards
      case 15:
        text += std::string(3000, '7') + "\n";
        break;  // overlong_line
      default:
        break;
    }
  }
  write_all(s, text);

  ASSERT_EQ(wait_value(d.port(), "emitted", 20), 20.0) << d.stderr_text();
  ASSERT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "dropped") >= 7; }));
  const json stage = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage["counters"]["emitted"], 20);
  EXPECT_EQ(stage["counters"]["dropped"], 7);
  EXPECT_EQ(stage["details"]["dropped"]["malformed"], 2);
  EXPECT_EQ(stage["details"]["dropped"]["not_finite"], 2);
  EXPECT_EQ(stage["details"]["dropped"]["out_of_range"], 1);
  EXPECT_EQ(stage["details"]["dropped"]["time_backwards"], 1);
  EXPECT_EQ(stage["details"]["dropped"]["overlong_line"], 1);
  EXPECT_EQ(stage_value(stage, "connections"), 1);
  EXPECT_EQ(stage["gauges"]["connected"], 1);

  const std::string metrics = http_get(d.port(), "/metrics").body;
  const std::string sensor_label = "stage=\"sensor\"";
  EXPECT_EQ(metric_value(metrics, "marionette_stage_emitted_total", {sensor_label}), 20.0);
  EXPECT_EQ(metric_value(metrics, "marionette_stage_dropped_total", {sensor_label}), 7.0);
  for (const auto& [reason, count] : std::vector<std::pair<std::string, double>>{{"malformed", 2},
                                                                                 {"not_finite", 2},
                                                                                 {"out_of_range", 1},
                                                                                 {"time_backwards", 1},
                                                                                 {"overlong_line", 1}})
    EXPECT_EQ(metric_value(metrics, "marionette_stage_events_total",
                           {sensor_label, "name=\"dropped\"", "reason=\"" + reason + "\""}),
              count)
        << reason;

  // The first sample on /ws carries the line's values in SI units, with its button.
  const auto first = read_until(ws, 10s, [](const json& m) { return m["type"] == "imu"; });
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ((*first)["t"].get<double>(), 0.010);
  EXPECT_EQ((*first)["gyro"], json::array({0.5, -1.25, 0.0}));
  EXPECT_EQ((*first)["accel"], json::array({0.0, 0.0, 9.75}));
  EXPECT_EQ((*first)["mag"], json::array({20.0, 0.0, -40.0}));
  EXPECT_EQ((*first)["buttons"], 1);
}

TEST(SensorChain, TcpConnectReconnectsWhenTheSensorDropsAndComesBack) {
  asio::io_context ioc;
  auto acceptor = std::make_unique<tcp::acceptor>(ioc, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  no_inherit(acceptor->native_handle());
  const uint16_t sensor_port = acceptor->local_endpoint().port();
  daemon_process d(sensor_only("sensor.tcp", {{"connect", "127.0.0.1:" + std::to_string(sensor_port)},
                                              {"reconnect_min_s", 0.05},
                                              {"reconnect_max_s", 0.2}}));
  double t = 0.0;
  auto serve_one = [&](int lines) {
    tcp::socket s = acceptor->accept();
    std::string text;
    for (int i = 0; i < lines; ++i) text += rest_line(t += 0.01) + "\n";
    write_all(s, text);
    return s;
  };
  {
    tcp::socket first = serve_one(10);
    ASSERT_EQ(wait_value(d.port(), "emitted", 10), 10.0) << d.stderr_text();
  }  // the sensor drops the connection
  {
    tcp::socket second = serve_one(10);  // the stage came back on its own
    ASSERT_EQ(wait_value(d.port(), "emitted", 20), 20.0) << d.stderr_text();
    EXPECT_EQ(stage_value(pipeline_stage(d.port(), "sensor"), "connections"), 2);
    EXPECT_EQ(pipeline_stage(d.port(), "sensor")["gauges"]["connected"], 1);
  }
  // The sensor's server goes away altogether: connecting fails (counted), then it is back.
  acceptor.reset();
  EXPECT_GE(wait_value(d.port(), "connect_failures", 2), 2.0);
  EXPECT_EQ(pipeline_stage(d.port(), "sensor")["gauges"]["connected"], 0);
  acceptor = std::make_unique<tcp::acceptor>(ioc);
  acceptor->open(tcp::v4());
  acceptor->set_option(tcp::acceptor::reuse_address(true));
  acceptor->bind(tcp::endpoint(asio::ip::make_address("127.0.0.1"), sensor_port));
  no_inherit(acceptor->native_handle());
  acceptor->listen();
  tcp::socket third = serve_one(5);
  ASSERT_EQ(wait_value(d.port(), "emitted", 25), 25.0) << d.stderr_text();
  const json stage = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage_value(stage, "connections"), 3);
  EXPECT_EQ(stage["counters"]["dropped"], 0);
}

TEST(SensorChain, UdpDatagramsOfJsonLines) {
  daemon_process d(sensor_only("sensor.udp", {{"listen", "127.0.0.1:0"}, {"format", "json"}}));
  const uint16_t sensor_port = logged_sensor_port(d);
  ws_client ws(d.port(), "/ws?topics=imu");
  ASSERT_TRUE(ws.read_json(10s));

  asio::io_context ioc;
  asio::ip::udp::socket s(ioc, asio::ip::udp::v4());
  const asio::ip::udp::endpoint to(asio::ip::make_address("127.0.0.1"), sensor_port);
  int seq = 0;
  for (int datagram = 0; datagram < 30; ++datagram) {
    std::string text;
    for (int k = 0; k < 2; ++k, ++seq)  // two samples per datagram, the last without a newline
      text += json({{"t", 0.01 * (seq + 1)},
                    {"seq", seq},
                    {"gyro_dps", {90, 0, 0}},
                    {"accel_g", {0, 0, 1}},
                    {"mag", {20, 0, -40}}})
                  .dump() +
              (k == 0 ? "\n" : "");
    s.send_to(asio::buffer(text), to);
    if (datagram == 10) s.send_to(asio::buffer(std::string("{\"t\": oops}")), to);  // malformed
    std::this_thread::sleep_for(1ms);  // a sensor's pace, so a loaded machine's socket buffer keeps up
  }
  ASSERT_EQ(wait_value(d.port(), "emitted", 60), 60.0) << d.stderr_text();
  ASSERT_EQ(wait_value(d.port(), "dropped.malformed", 1), 1.0);
  const json stage = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage_value(stage, "sequence_gaps"), 0);
  EXPECT_EQ(stage["gauges"]["connected"], 1);

  const auto first = read_until(ws, 10s, [](const json& m) { return m["type"] == "imu"; });
  ASSERT_TRUE(first);
  EXPECT_DOUBLE_EQ((*first)["t"].get<double>(), 0.01);
  EXPECT_NEAR((*first)["gyro"][0].get<double>(), M_PI / 2,
              1e-4);  // deg/s converted to rad/s (the stream rounds)
  EXPECT_NEAR((*first)["accel"][2].get<double>(), 9.80665, 1e-4);  // g converted to m/s²
}

TEST(SensorChain, SerialDeviceThroughAPseudoTerminalUnpluggedAndBack) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("marionette-serial-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto device = dir / "ttyIMU";
  auto pty = std::make_unique<pseudo_serial>(device);
  daemon_process d(
      sensor_only("sensor.serial", {{"device", device.string()}, {"baud", 115200}, {"reopen_s", 0.1}}));
  ASSERT_EQ(wait_value(d.port(), "connections", 1), 1.0) << d.stderr_text();

  double t = 0.0;
  std::string text = "t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons\n";
  for (int i = 0; i < 10; ++i) text += rest_line(t += 0.01) + "\n";
  pty->write(text);
  ASSERT_EQ(wait_value(d.port(), "emitted", 10), 10.0) << d.stderr_text();

  const json stage = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage["gauges"]["connected"], 1);
  EXPECT_EQ(stage["counters"]["dropped"], 0);

  // Unplugged: the path goes and the line hangs up; the stage says so and waits for it.
  pty.reset();
  ASSERT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "connected") == 0.0; }))
      << d.stderr_text();
  EXPECT_TRUE(wait_for_log(d, "lost .*ttyIMU.*reopening")) << d.stderr_text();

  // Plugged in again (another pts behind the same path): reopened, and read from the start.
  pty = std::make_unique<pseudo_serial>(device);
  ASSERT_EQ(wait_value(d.port(), "connections", 2), 2.0) << d.stderr_text();
  text = "t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons\n";
  for (int i = 0; i < 10; ++i) text += rest_line(t += 0.01) + "\n";
  pty->write(text);
  ASSERT_EQ(wait_value(d.port(), "emitted", 20), 20.0) << d.stderr_text();
  const json again = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(again["gauges"]["connected"], 1);
  EXPECT_EQ(again["counters"]["dropped"], 0);
  pty.reset();
  d.stop(SIGTERM, 10s);
  std::filesystem::remove_all(dir);
}

namespace sensor_chain_test {

// Sensor time over wall time of the imu messages a client receives during `window`.
double replay_pace(uint16_t port, std::chrono::milliseconds window) {
  ws_client ws(port, "/ws?topics=imu");
  const auto first = read_until(ws, 10s, [](const json& m) { return m["type"] == "imu"; });
  if (!first) return NAN;
  const auto wall0 = std::chrono::steady_clock::now();
  const double t0 = (*first)["t"].get<double>();
  double t1 = t0;
  auto wall1 = wall0;
  while (std::chrono::steady_clock::now() - wall0 < window) {
    const auto m = ws.read_json(5s);
    if (!m) break;
    if ((*m)["type"] != "imu") continue;
    t1 = (*m)["t"].get<double>();
    wall1 = std::chrono::steady_clock::now();
  }
  return (t1 - t0) / std::chrono::duration<double>(wall1 - wall0).count();
}

}  // namespace sensor_chain_test

TEST(SensorChain, ReplayKeepsTheWallClockPaceAtRealTimeAndAtAFactor) {
  {
    daemon_process d(sensor_only("sensor.replay", {{"file", demo_replay_path()}, {"rate", "realtime"}}));
    const double pace = replay_pace(d.port(), 2500ms);
    EXPECT_GT(pace, 0.8);  // generous: a loaded machine delays delivery, not the sensor clock
    EXPECT_LT(pace, 1.25);
  }
  {
    daemon_process d(sensor_only("sensor.replay", {{"file", demo_replay_path()}, {"rate", 3}}));
    const double pace = replay_pace(d.port(), 2500ms);
    EXPECT_GT(pace, 2.4);
    EXPECT_LT(pace, 3.75);
  }
}

TEST(SensorChain, ReplayAsFastAsPossibleLosesNothingAndCountsGarbage) {
  // Two passes of the demo recording (93 s of sensor time) and three garbage lines.
  const csv_recording rec = read_csv_recording(demo_replay_path());
  const double shift = rec.t.back() + 0.02;
  const auto file =
      std::filesystem::temp_directory_path() / ("marionette-replay-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream out(file);
    out << rec.header << "\n";
    for (const auto& l : rec.lines) out << l << "\n";
    out << "garbage\n1,2\n" << rec.t.back() - 1.0 << ",0,0,0,0,0,9.8,20,0,-40\n";
    for (size_t i = 0; i < rec.lines.size(); ++i) {
      const std::string rest = rec.lines[i].substr(rec.lines[i].find(','));
      out << rec.t[i] + shift << rest << "\n";
    }
  }
  const double all = 2.0 * static_cast<double>(rec.lines.size());
  daemon_process d(sensor_only("sensor.replay", {{"file", file.string()}, {"rate", "max"}}));
  // At real time this would take 93 s; "max" is done long before the deadline.
  EXPECT_EQ(wait_value(d.port(), "emitted", all, 30000ms), all) << d.stderr_text();
  ASSERT_TRUE(wait_for_log(d, "replay of .* finished"));
  const json stage = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage["details"]["dropped"]["malformed"], 2);
  EXPECT_EQ(stage["details"]["dropped"]["time_backwards"], 1);
  EXPECT_EQ(stage["gauges"]["connected"], 0);  // done playing
  std::filesystem::remove(file);
}
