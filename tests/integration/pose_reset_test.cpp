// POST /api/pose/reset against the real daemon and modules: a sensor over real TCP turns the hand,
// puppetry turns the arm with it, and a full reset takes the hand as it is for the reference from
// the very next sample on (reset_blend 0), which /ws shows.
#include <gtest/gtest.h>

#include <boost/asio/write.hpp>
#include <cmath>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace pose_reset_test {

// A csv line of a level board turned `yaw` about the vertical (gyro wz), gravity and the earth's
// field seen from it.
std::string level_line(double t, double yaw, double wz) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  // The field (0, 20, -42) uT ENU seen in the body frame of a board turned by yaw.
  char line[200];
  std::snprintf(line, sizeof line, "%.3f,0,0,%.5f,0,0,9.81,%.5f,%.5f,-42,0\n", t, wz, 20 * s, 20 * c);
  return line;
}

double angle(const json& a, const json& b) {
  double dot = 0;
  for (int i = 0; i < 4; ++i) dot += a[i].get<double>() * b[i].get<double>();
  return 2 * std::acos(std::min(1.0, std::abs(dot)));
}

// The right upper arm's rotation in the pose of the sample at time t (null if none comes in 5 s).
json arm_at(ws_client& ws, double t) {
  const auto m = read_until(ws, 5000ms, [t](const json& j) {
    return j.value("type", "") == "pose" && std::abs(j["t"].get<double>() - t) < 1e-9;
  });
  return m ? (*m)["q"]["rightUpperArm"] : json();
}

}  // namespace pose_reset_test

using namespace pose_reset_test;

TEST(PoseReset, AFullResetTakesEffectWithTheNextSample) {
  daemon_process d(plugin_config(json::array(
      {{{"id", "sensor"},
        {"stage", "sensor.tcp"},
        {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}},
       {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
       {{"id", "synthesizer"},
        {"stage", "synthesizer.ica"},
        {"params",
         {{"clips_dir", std::string(MARIONETTE_SOURCE_DIR) + "/data/clips"}, {"reset_blend", 0}}}}})));
  ASSERT_EQ(http_request(d.port(), "POST", "/api/mappings",
                         R"({"id": "arm", "mode": "puppetry", "joints": ["rightArm"], "alpha": 1.0})",
                         {{"Content-Type", "application/json"}})
                .status,
            201u);
  ws_client ws(d.port(), "/ws");
  asio::io_context io;
  tcp::socket board(io);
  board.connect({asio::ip::make_address("127.0.0.1"), logged_sensor_port(d)});
  // A client keeps only the newest pose, so each burst is read at its last sample.
  std::string lines = "t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons\n";
  double t = 0, yaw = 0;
  for (int i = 0; i < 30; ++i, t += 0.01) lines += level_line(t, yaw, 0);
  asio::write(board, asio::buffer(lines));
  const json rest = arm_at(ws, t - 0.01);
  lines.clear();
  for (int i = 0; i < 80; ++i, t += 0.01, yaw += 0.01) lines += level_line(t, yaw, 1.0);  // 0.8 rad
  for (int i = 0; i < 20; ++i, t += 0.01) lines += level_line(t, yaw, 0);
  asio::write(board, asio::buffer(lines));
  const json turned = arm_at(ws, t - 0.01);
  ASSERT_TRUE(rest.is_array() && turned.is_array());
  EXPECT_NEAR(angle(rest, turned), 0.8, 0.1);  // the arm follows the hand

  const http_result r = http_request(d.port(), "POST", "/api/pose/reset", R"({"mode": "full"})",
                                     {{"Content-Type", "application/json"}});
  ASSERT_EQ(r.status, 200u) << r.body;
  asio::write(board, asio::buffer(level_line(t, yaw, 0)));
  const json after = arm_at(ws, t);
  ASSERT_TRUE(after.is_array());
  EXPECT_LT(angle(rest, after), 0.02)
      << "the arm is back at its reference with the first sample after the reset";
}
