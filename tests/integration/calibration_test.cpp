// The calibration procedures of the fusion stage against the real daemon, on the distorted
// synthetic sensor of `marionette simulate` streaming over real TCP: each fit gives back the
// distortion it was made with, is applied and kept in the overlay across a restart; a poor one is
// refused with its reason and changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

namespace calibration_test {

json sensor_and_fusion() {
  return plugin_config(
      json::array({{{"id", "sensor"},
                    {"stage", "sensor.tcp"},
                    {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}},
                   {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}}}));
}

const std::map<std::string, std::string> json_body{{"Content-Type", "application/json"}};

http_result start(uint16_t port, const std::string& kind, const json& options = json::object()) {
  return http_request(port, "POST", "/api/calibration/" + kind, options.dump(), json_body);
}

// Plays a script of the simulated sensor into the daemon's sensor.tcp, 10 times real time.
void simulate(const daemon_process& d, const std::string& script,
              const std::vector<std::string>& distortion) {
  std::vector<std::string> args{"simulate", "--connect", "127.0.0.1:" + std::to_string(logged_sensor_port(d)),
                                "--script", script,      "--speed",
                                "10"};
  args.insert(args.end(), distortion.begin(), distortion.end());
  const run_result r = run_marionette(args, std::chrono::seconds(60));
  ASSERT_EQ(r.status, 0) << r.err;
}

// The result of `kind` once the procedure finished (null after 20 s).
json result_of(uint16_t port, const std::string& kind) {
  json last;
  eventually([&] {
    last = http_get(port, "/api/calibration").json()["last"][kind];
    return !last.is_null();
  });
  return last;
}

double distance(const json& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < 3; ++i) s += std::pow(a[i].get<double>() - b[i], 2);
  return std::sqrt(s);
}

daemon_options in(const fs::path& data) {
  daemon_options o;
  o.data_dir = data;
  return o;
}

}  // namespace calibration_test

using namespace calibration_test;

TEST(Calibration, TheMagnetometerFitUndoesHardAndSoftIronAndIsKeptAcrossARestart) {
  const fs::path data = fs::temp_directory_path() / ("marionette-calibration-" + std::to_string(::getpid()));
  fs::remove_all(data);
  const std::vector<double> hard_iron{12, -30, 8};
  json result;
  {
    daemon_process d(sensor_and_fusion(), {}, in(data));
    const http_result started = start(d.port(), "mag");
    ASSERT_EQ(started.status, 202u) << started.body;
    EXPECT_EQ(started.json()["procedure"]["kind"], "mag");
    EXPECT_EQ(started.json()["procedure"]["bins"].size(), 80u);
    EXPECT_EQ(start(d.port(), "gyro").status, 409u);  // one at a time
    simulate(d, "tumble",
             {"--mag-offset", "12,-30,8", "--mag-matrix", "1.1,0.05,0,0.05,0.9,0.02,0,0.02,1.0"});
    result = result_of(d.port(), "mag");
    ASSERT_TRUE(result.value("ok", false)) << result.dump();
    EXPECT_TRUE(result["applied"].get<bool>()) << result.dump();
    const double field = result["quality"]["field_ut"].get<double>();
    const double error = distance(result["calibration"]["mag_offset"], hard_iron) / field;
    std::printf(
        "calibration figures: mag offset error %.4f %% of the field (%.2f uT), coverage %.2f, residual "
        "%.4f\n",
        100 * error, field, result["quality"]["coverage"].get<double>(),
        result["quality"]["residual"].get<double>());
    EXPECT_LT(error, 0.01);
    // The soft iron undone up to scale: M D is a multiple of the identity.
    const json& m = result["calibration"]["mag_matrix"];
    const double d_rows[3][3] = {{1.1, 0.05, 0}, {0.05, 0.9, 0.02}, {0, 0.02, 1.0}};
    double md[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) md[i][j] += m[i][k].get<double>() * d_rows[k][j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(md[i][j] / md[0][0], i == j ? 1.0 : 0.0, 0.01) << i << "," << j;
    // The stage runs with it, and GET /api/pipeline says it comes from the overlay.
    const json fusion = pipeline_stage(d.port(), "fusion");
    EXPECT_EQ(fusion["params"]["calibration"]["mag_offset"], result["calibration"]["mag_offset"]);
    EXPECT_EQ(fusion["sources"]["params"]["calibration"]["mag_offset"], "overlay");
    EXPECT_EQ(fusion["sources"]["params"]["calibration"]["gyro_offset"], "default");
    EXPECT_EQ(http_get(d.port(), "/api/calibration").json()["calibration"]["mag_offset"],
              result["calibration"]["mag_offset"]);
    EXPECT_EQ(d.stop(SIGTERM, 10000ms), 0);
  }
  daemon_process again(sensor_and_fusion(), {}, in(data));
  EXPECT_EQ(pipeline_stage(again.port(), "fusion")["params"]["calibration"]["mag_offset"],
            result["calibration"]["mag_offset"]);
  // Back to no magnetometer calibration, kept too.
  const http_result reset = http_request(again.port(), "DELETE", "/api/calibration/mag");
  ASSERT_EQ(reset.status, 200u) << reset.body;
  EXPECT_EQ(reset.json()["calibration"]["mag_offset"], json({0.0, 0.0, 0.0}));
  EXPECT_EQ(pipeline_stage(again.port(), "fusion")["params"]["calibration"]["mag_offset"],
            json({0.0, 0.0, 0.0}));
  fs::remove_all(data);
}

TEST(Calibration, TheGyroOffsetIsTheMeanAtRestAndTheAccelerometerComesFromSixPoses) {
  daemon_process d(sensor_and_fusion());
  ASSERT_EQ(start(d.port(), "gyro", {{"seconds", 2}}).status, 202u);
  simulate(d, "still", {"--gyro-bias", "0.02,-0.01,0.005"});
  json gyro = result_of(d.port(), "gyro");
  ASSERT_TRUE(gyro.value("ok", false)) << gyro.dump();
  EXPECT_TRUE(gyro["applied"].get<bool>());
  const double gyro_error = distance(gyro["calibration"]["gyro_offset"], {0.02, -0.01, 0.005});
  std::printf("calibration figures: gyro offset error %.5f rad/s of a %.5f rad/s bias\n", gyro_error,
              std::sqrt(0.02 * 0.02 + 0.01 * 0.01 + 0.005 * 0.005));
  EXPECT_LT(gyro_error, 0.0015);
  // The simulated sensor reports its temperature: the offset is referred to it.
  EXPECT_NEAR(gyro["calibration"]["gyro_temperature_ref_c"].get<double>(), 27.5, 0.5) << gyro.dump();

  ASSERT_EQ(start(d.port(), "accel").status, 202u);
  simulate(d, "six-pose", {"--accel-offset", "0.2,-0.1,0.15", "--accel-scale", "1.02,0.98,1.01"});
  const json accel = result_of(d.port(), "accel");
  ASSERT_TRUE(accel.value("ok", false)) << accel.dump();
  EXPECT_TRUE(accel["applied"].get<bool>());
  const double offset_error = distance(accel["calibration"]["accel_offset"], {0.2, -0.1, 0.15}) / 9.80665;
  const std::vector<double> scale{1.02, 0.98, 1.01};
  double scale_error = 0;
  for (int i = 0; i < 3; ++i)
    scale_error = std::max(scale_error,
                           std::abs(accel["calibration"]["accel_matrix"][i][i].get<double>() * scale[i] - 1));
  std::printf("calibration figures: accel offset error %.4f %% of g, scale error %.4f %%\n",
              100 * offset_error, 100 * scale_error);
  EXPECT_LT(offset_error, 0.01);
  EXPECT_LT(scale_error, 0.005);
  const json calibration = pipeline_stage(d.port(), "fusion")["params"]["calibration"];
  EXPECT_EQ(calibration["gyro_offset"], gyro["calibration"]["gyro_offset"]);  // both kept
  EXPECT_EQ(calibration["accel_offset"], accel["calibration"]["accel_offset"]);
}

TEST(Calibration, APoorFitIsRefusedWithItsReasonAndBadRequestsChangeNothing) {
  daemon_process d(sensor_and_fusion());
  ASSERT_EQ(start(d.port(), "mag").status, 202u);
  simulate(d, "turn", {"--mag-offset", "12,-30,8"});  // level: a ring, not a sphere
  const http_result stopped = http_request(d.port(), "POST", "/api/calibration/stop", "{}", json_body);
  ASSERT_EQ(stopped.status, 200u) << stopped.body;
  const json answer = stopped.json();
  const json& result = answer["result"];
  EXPECT_FALSE(result["ok"].get<bool>());
  EXPECT_FALSE(result["applied"].get<bool>());
  EXPECT_NE(result["reason"].get<std::string>().find("of the sphere"), std::string::npos) << result.dump();
  EXPECT_EQ(pipeline_stage(d.port(), "fusion")["params"]["calibration"]["mag_offset"], json({0.0, 0.0, 0.0}));
  EXPECT_FALSE(fs::exists(d.dir() / "data" / "overlay.json"));

  EXPECT_EQ(http_request(d.port(), "POST", "/api/calibration/stop", "{}", json_body).status, 409u);
  EXPECT_EQ(start(d.port(), "compass").status, 404u);
  EXPECT_EQ(start(d.port(), "gyro", {{"seconds", -1}}).status, 422u);
  EXPECT_EQ(start(d.port(), "mag", {{"seconds", 2}}).status, 422u);
  EXPECT_EQ(http_request(d.port(), "POST", "/api/calibration/gyro", "{", json_body).status, 400u);
  EXPECT_EQ(http_request(d.port(), "POST", "/api/calibration/gyro", "{}",
                         {{"Content-Type", "application/json"}, {"Origin", "http://evil.example"}})
                .status,
            403u);
  EXPECT_EQ(http_request(d.port(), "DELETE", "/api/calibration/gyro", "", {{"Origin", "http://evil.example"}})
                .status,
            403u);
  EXPECT_EQ(
      http_request(d.port(), "POST", "/api/calibration/gyro", "{}", {{"Content-Type", "text/plain"}}).status,
      415u);
  EXPECT_TRUE(http_get(d.port(), "/api/calibration").json()["procedure"].is_null());
  // A cancelled procedure leaves no result.
  ASSERT_EQ(start(d.port(), "accel").status, 202u);
  EXPECT_EQ(http_request(d.port(), "POST", "/api/calibration/stop", "{}", json_body).json(),
            json({{"cancelled", "accel"}}));
  EXPECT_TRUE(http_get(d.port(), "/api/calibration").json()["last"]["accel"].is_null());
}
