// The gyro offset procedure on the distorted synthetic sensor: the bias from a still stretch,
// motion restarting the count, the temperature, the timeout.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "distorted_sensor.hpp"
#include "fusion_params.hpp"
#include "gyro_bias_calibration.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

namespace {

mf::calibration_state feed(mf::gyro_bias_calibration& c, const std::vector<mar_imu_sample>& samples) {
  for (const auto& s : samples)
    if (c.add(s) == mf::calibration_state::done) break;
  return c.state();
}

}  // namespace

// The figures. The mean of n = 300 samples with 0.003 rad/s of noise has a standard error of
// 0.00017 rad/s per axis, 0.0003 rad/s for the vector: the bound 0.0008 rad/s (1 % of the 0.0142
// rad/s bias plus 4 standard errors of the vector) is met with a wide margin by a correct mean,
// and missed by a mean taken while moving (the turn's rate is 0.25 rad/s).
TEST(FusionGyroBiasCalibration, StillRecoversTheBias) {
  const auto sensor = distorted_sensor(41);
  mf::gyro_bias_calibration c;
  EXPECT_EQ(c.state(), mf::calibration_state::waiting_for_rest);
  std::vector<mf::calibration_state> seen;
  for (const auto& s : record("still", sensor)) {
    const auto state = c.add(s);
    if (seen.empty() || seen.back() != state) seen.push_back(state);
    if (state == mf::calibration_state::collecting) EXPECT_LT(c.progress(), 1.0);
  }
  ASSERT_EQ(c.state(), mf::calibration_state::done) << c.reason();
  EXPECT_EQ(seen, (std::vector<mf::calibration_state>{mf::calibration_state::waiting_for_rest,
                                                      mf::calibration_state::collecting,
                                                      mf::calibration_state::done}));
  const mf::gyro_bias_result& r = c.result();
  EXPECT_TRUE(r.ok);
  const Eigen::Vector3d error = Eigen::Vector3d(r.offset[0], r.offset[1], r.offset[2]) - sensor.gyro_bias;
  const double bound = 0.01 * sensor.gyro_bias.norm() + 4.0 * sensor.gyro_noise * std::sqrt(3.0 / 300.0);
  std::printf(
      "[ figures  ] gyro bias: error %.6f rad/s (%.2f %% of |bias| %.4f rad/s; bound %.5f), noise sd %.5f "
      "%.5f %.5f rad/s, %.2f s, %zu samples\n",
      error.norm(), 100 * error.norm() / sensor.gyro_bias.norm(), sensor.gyro_bias.norm(), bound,
      r.noise_sd[0], r.noise_sd[1], r.noise_sd[2], r.seconds, r.samples);
  EXPECT_LT(error.norm(), bound);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.noise_sd[i], sensor.gyro_noise, 0.15 * sensor.gyro_noise);
  EXPECT_NEAR(r.seconds, 3.0, 0.011);
  EXPECT_EQ(r.samples, 301u);
  EXPECT_DOUBLE_EQ(r.temperature_c, sensor.temperature);
  EXPECT_EQ(r.restarts, 0);
  EXPECT_DOUBLE_EQ(c.progress(), 1.0);
}

// Still for 2.5 s of collecting, a nudge, still again: the count starts over, and the result is
// the second stretch's (a nudged mean would be off by the nudge's rate).
TEST(FusionGyroBiasCalibration, MotionRestartsTheCount) {
  auto sensor = distorted_sensor(42);
  const auto still = record("still", sensor);
  std::vector<mar_imu_sample> samples(still.begin(), still.begin() + 400);  // 1.5 s to rest + 2.5 s
  // 0.3 s turning at 0.5 rad/s about z.
  for (int i = 0; i < 30; ++i) {
    mar_imu_sample s = still[400 + i];
    s.gyro[2] += 0.5;
    samples.push_back(s);
  }
  samples.insert(samples.end(), still.begin() + 430, still.end());
  mf::gyro_bias_calibration c;
  double progress_before = 0.0;
  bool restarted = false;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double before = c.progress();
    c.add(samples[i]);
    if (i == 399) progress_before = c.progress();
    if (c.progress() < before) restarted = true;
  }
  EXPECT_GT(progress_before, 0.75);
  EXPECT_TRUE(restarted);
  ASSERT_EQ(c.state(), mf::calibration_state::done) << c.reason();
  EXPECT_EQ(c.result().restarts, 1);
  EXPECT_NEAR(c.result().seconds, 3.0, 0.011);
  EXPECT_NEAR(c.result().offset[2], sensor.gyro_bias.z(), 0.0005);
}

TEST(FusionGyroBiasCalibration, NoStillnessTimesOut) {
  mf::gyro_bias_calibration_settings settings;
  settings.timeout = 20.0;
  mf::gyro_bias_calibration c(settings);
  // The tumble is still for its first second (and its slow start looks still for a while more),
  // then never stops.
  EXPECT_EQ(feed(c, record("tumble", distorted_sensor(43))), mf::calibration_state::failed);
  EXPECT_EQ(c.reason(), "no 3 s of stillness within 20 s (the longest still stretch was 1.3 s)");
  EXPECT_FALSE(c.result().ok);
  EXPECT_FALSE(c.result().to_json().contains("calibration"));
}

TEST(FusionGyroBiasCalibration, ResultMergesIntoTheFusionParams) {
  mf::gyro_bias_calibration c;
  ASSERT_EQ(feed(c, record("still", distorted_sensor(44))), mf::calibration_state::done);
  const nlohmann::json j = c.result().to_json();
  EXPECT_EQ(j["calibration"]["gyro_temperature_ref_c"], 27.5);
  EXPECT_EQ(j["quality"]["temperature_c"], 27.5);
  EXPECT_EQ(j["quality"]["samples"], 301);
  const mf::fusion_settings parsed = mf::parse_fusion_params({{"calibration", j["calibration"]}});
  EXPECT_EQ(parsed.preprocess.calibration.gyro_offset, c.result().offset);
  EXPECT_EQ(parsed.preprocess.calibration.gyro_temperature_ref, 27.5);

  // Without a temperature the reference is left out (and reported as null).
  auto samples = record("still", distorted_sensor(45));
  for (auto& s : samples) {
    s.flags &= ~MAR_IMU_HAS_TEMPERATURE;
    s.temperature = std::nan("");
  }
  mf::gyro_bias_calibration c2;
  ASSERT_EQ(feed(c2, samples), mf::calibration_state::done);
  const nlohmann::json j2 = c2.result().to_json();
  EXPECT_FALSE(j2["calibration"].contains("gyro_temperature_ref_c"));
  EXPECT_TRUE(j2["quality"]["temperature_c"].is_null());
  EXPECT_NO_THROW(mf::parse_fusion_params({{"calibration", j2["calibration"]}}));
}
