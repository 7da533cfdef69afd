// The live sensor view against the real daemon: GET /api/sensor and the /ws topic "sensor" for
// the demo's replay, and for a board streaming over real TCP with its gyro in deg/s and a
// malformed line, which the checks and the drop counters must name.
#include <gtest/gtest.h>

#include <boost/asio/write.hpp>
#include <cmath>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace sensor_view_test {

const json* check_of(const json& report, const std::string& id) {
  for (const auto& c : report["checks"])
    if (c["id"] == id) return &c;
  return nullptr;
}

struct vec {
  double x, y, z;
};
vec cross(vec a, vec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// A board held still for 2 s, turned slowly about each of its axes in turn (at most 0.5 rad/s: in
// deg/s that is still inside the sensor's range), then held still again, at 100 Hz: the body-frame
// views of gravity and of the earth's field follow dv/dt = -w x v; the gyro is sent times
// `gyro_scale` (57.2958: a board that sends deg/s).
std::string turning_board(double gyro_scale, double seconds) {
  vec g{0, 0, 9.81}, m{0, 20, -42};
  std::string out;
  const double dt = 0.01;
  for (int i = 0; i * dt < seconds; ++i) {
    const double t = i * dt;
    const int phase = static_cast<int>((t - 2.0) / 3.0);
    vec w{0, 0, 0};
    if (t >= 2.0 && phase < 6) {
      const double rate = 0.5 * std::sin(t * 2.1);
      (phase % 3 == 0 ? w.x : phase % 3 == 1 ? w.y : w.z) = rate;
    }
    char line[200];
    std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,0\n", t,
                  w.x * gyro_scale, w.y * gyro_scale, w.z * gyro_scale, g.x, g.y, g.z, m.x, m.y, m.z);
    out += line;
    for (vec* v : {&g, &m}) {  // exact enough at this step: the fit sees 1e-4 relative error
      const vec d = cross(w, *v);
      *v = {v->x - d.x * dt, v->y - d.y * dt, v->z - d.z * dt};
    }
  }
  return out;
}

}  // namespace sensor_view_test

using namespace sensor_view_test;

TEST(SensorView, TheDemoReplayIsMeasuredAndCheckedOverRestAndTheStream) {
  daemon_process d(plugin_config(
      json::array({{{"id", "sensor"},
                    {"stage", "sensor.replay"},
                    {"params", {{"file", demo_replay_path()}, {"loop", true}, {"rate", "realtime"}}}},
                   {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}}})));
  json r;
  ASSERT_TRUE(eventually([&] {
    r = http_get(d.port(), "/api/sensor").json();
    return r["samples"].get<double>() > 150 && r["rate"]["hz"].is_number();
  })) << r.dump();
  EXPECT_EQ(r["stage"], "sensor");
  EXPECT_EQ(r["stage_type"], "sensor.replay");
  // The phone recorded at about 53 Hz.
  EXPECT_NEAR(r["rate"]["hz"].get<double>(), 53.0, 5.0) << r["rate"].dump();
  ASSERT_NE(check_of(r, "accel_units"), nullptr);
  ASSERT_NE(check_of(r, "mag"), nullptr);
  EXPECT_NE((*check_of(r, "samples"))["status"], "fail");
  EXPECT_EQ(http_get(d.port(), "/api/sensor?stage=fusion").status, 404u);
  EXPECT_EQ(http_get(d.port(), "/api/sensor?pipeline=nope").status, 404u);

  ws_client ws(d.port(), "/ws?topics=sensor");
  const auto m = read_until(ws, 5000ms, [](const json& j) { return j.value("type", "") == "sensor"; });
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ((*m)["stage"], "sensor");
  EXPECT_TRUE((*m)["checks"].is_array());
}

TEST(SensorView, ABoardSendingDegreesPerSecondIsToldSoAndItsBadLinesCounted) {
  daemon_process d(
      plugin_config(json::array({{{"id", "sensor"},
                                  {"stage", "sensor.tcp"},
                                  {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}}})));
  asio::io_context io;
  tcp::socket board(io);
  board.connect({asio::ip::make_address("127.0.0.1"), logged_sensor_port(d)});
  asio::write(board, asio::buffer(std::string("t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons\n0.000,1,2\n")));
  asio::write(board, asio::buffer(turning_board(57.29578, 24.0)));
  json r;
  ASSERT_TRUE(eventually([&] {
    r = http_get(d.port(), "/api/sensor").json();
    return r["samples"] == 2400;
  })) << r.dump();
  EXPECT_EQ(r["dropped"]["malformed"], 1) << r["dropped"].dump();
  const json& gyro = *check_of(r, "gyro_units");
  EXPECT_EQ(gyro["status"], "fail") << r.dump();
  EXPECT_NE(gyro["message"].get<std::string>().find("57x too large"), std::string::npos) << gyro.dump();
  EXPECT_EQ((*check_of(r, "accel_units"))["status"], "ok") << r.dump();
  EXPECT_EQ((*check_of(r, "mag"))["status"], "ok") << r.dump();
}

TEST(SensorView, TheSameBoardInRadiansPerSecondPassesEveryCheck) {
  daemon_process d(
      plugin_config(json::array({{{"id", "sensor"},
                                  {"stage", "sensor.tcp"},
                                  {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}}})));
  asio::io_context io;
  tcp::socket board(io);
  board.connect({asio::ip::make_address("127.0.0.1"), logged_sensor_port(d)});
  asio::write(board, asio::buffer(turning_board(1.0, 24.0)));
  json r;
  ASSERT_TRUE(eventually([&] {
    r = http_get(d.port(), "/api/sensor").json();
    return r["samples"] == 2400;
  })) << r.dump();
  for (const char* id : {"accel_units", "gyro_units", "axes", "mag"})
    EXPECT_EQ((*check_of(r, id))["status"], "ok") << id << ": " << r.dump();
}
