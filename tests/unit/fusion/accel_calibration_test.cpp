// The six-pose accelerometer procedure on the distorted synthetic sensor: offset and scale from
// the six-pose script (poses held a few degrees off the axes), and the missing poses named.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "accel_calibration.hpp"
#include "distorted_sensor.hpp"
#include "fusion_params.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

TEST(FusionAccelCalibration, SixPoseRecoversOffsetAndScale) {
  const auto sensor = distorted_sensor(51);
  mf::accel_calibration c;
  std::vector<int> order;  // poses in the order they were first held
  for (const auto& s : record("six-pose", sensor)) {
    if (c.add(s) == mf::calibration_state::done) break;
    if (c.current_pose() >= 0 && (order.empty() || order.back() != c.current_pose()))
      order.push_back(c.current_pose());
  }
  ASSERT_EQ(c.state(), mf::calibration_state::done) << c.reason();
  EXPECT_EQ(order, (std::vector<int>{4, 0, 5, 1, 2}));  // the sixth (-y) completes the procedure
  const mf::accel_calibration_result& r = c.result();
  ASSERT_TRUE(r.ok);
  const double g = 9.80665;
  double offset_error = 0.0, scale_error = 0.0;
  for (int i = 0; i < 3; ++i) {
    offset_error = std::max(offset_error, std::abs(r.offset[i] - sensor.accel_bias[i]) / g);
    // M = diag(scale)^-1
    scale_error = std::max(scale_error, std::abs(r.matrix[4 * i] * sensor.accel_scale[i] - 1.0));
  }
  std::printf("[ figures  ] accel: offset error max %.4f %% of g, scale error max %.4f %%, residual %.2e\n",
              100 * offset_error, 100 * scale_error, r.residual);
  EXPECT_LT(offset_error, 0.01);
  EXPECT_LT(scale_error, 0.005);
  EXPECT_LT(r.residual, 1e-9);
  for (int i : {1, 2, 3, 5, 6, 7}) EXPECT_EQ(r.matrix[i], 0.0);
  EXPECT_TRUE(r.missing.empty());
  EXPECT_EQ(c.unaligned(), 0);
}

// Poses held off the axes: the Newton solution is exact where the axis-pair formula is not.
TEST(FusionAccelCalibration, TiltedPosesDoNotBiasTheFit) {
  const double g = 9.80665;
  const mf::vec3 offset{0.2, -0.1, 0.3}, scale{1.03, 0.97, 1.01};
  // True gravity directions 8 degrees off each axis.
  const double c = std::cos(8 * mf::deg_to_rad), s = std::sin(8 * mf::deg_to_rad);
  const mf::vec3 up[6] = {{c, s, 0}, {-c, 0, s}, {0, c, -s}, {s, -c, 0}, {0, s, c}, {-s, 0, -c}};
  std::array<mf::vec3, 6> means;
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < 3; ++i) means[k][i] = scale[i] * g * up[k][i] + offset[i];
  const mf::accel_calibration_result r = mf::fit_six_poses(means, g);
  ASSERT_TRUE(r.ok) << r.reason;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(r.offset[i], offset[i], 1e-9);
    EXPECT_NEAR(r.matrix[4 * i], 1.0 / scale[i], 1e-9);
  }
  // The axis-pair estimate alone would be off by (1 - cos 8 deg) ~ 1 % in scale.
  EXPECT_GT(std::abs(2.0 * g / (means[0][0] - means[1][0]) - 1.0 / scale[0]), 0.005);
}

TEST(FusionAccelCalibration, MissingPosesAreNamed) {
  const auto samples = record("six-pose", distorted_sensor(52));
  mf::accel_calibration c;
  // The first three poses (+z, +x, -z) and into the fourth's turn.
  const std::size_t three = static_cast<std::size_t>(3 * 7.0 * 100);
  for (std::size_t i = 0; i < three; ++i) c.add(samples[i]);
  EXPECT_EQ(c.missing(), (std::vector<std::string>{"-x", "+y", "-y"}));
  EXPECT_DOUBLE_EQ(c.progress(), 0.5);
  const mf::accel_calibration_result& r = c.finish();
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(c.state(), mf::calibration_state::failed);
  EXPECT_EQ(r.reason, "missing poses: -x, +y, -y (hold the sensor still with that axis up for 1 s)");
  const nlohmann::json j = r.to_json();
  EXPECT_FALSE(j.contains("calibration"));
  EXPECT_EQ(j["quality"]["missing"], (nlohmann::json{"-x", "+y", "-y"}));
  EXPECT_EQ(j["quality"]["poses"].size(), 3u);
  EXPECT_TRUE(j["quality"]["poses"].contains("+z"));
}

TEST(FusionAccelCalibration, TimesOutNamingTheMissingPoses) {
  mf::accel_calibration_settings settings;
  settings.timeout = 9.0;
  mf::accel_calibration c(settings);
  for (const auto& s : record("still", distorted_sensor(53))) c.add(s);
  EXPECT_EQ(c.state(), mf::calibration_state::failed);
  EXPECT_EQ(c.reason(),
            "timed out after 9 s: missing poses: +x, -x, +y, -y, -z (hold the sensor still with that axis up "
            "for 1 s)");
}

TEST(FusionAccelCalibration, ResultMergesIntoTheFusionParams) {
  mf::accel_calibration c;
  for (const auto& s : record("six-pose", distorted_sensor(54)))
    if (c.add(s) == mf::calibration_state::done) break;
  ASSERT_TRUE(c.result().ok) << c.reason();
  const nlohmann::json j = c.result().to_json();
  EXPECT_EQ(j["quality"]["poses"].size(), 6u);
  EXPECT_EQ(j["quality"]["gravity"], 9.80665);
  const mf::fusion_settings parsed = mf::parse_fusion_params({{"calibration", j["calibration"]}});
  EXPECT_EQ(parsed.preprocess.calibration.accel_offset, c.result().offset);
  EXPECT_EQ(parsed.preprocess.calibration.accel_matrix, c.result().matrix);
}
