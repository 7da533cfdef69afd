#include <gtest/gtest.h>

#include <cmath>

#include "lowpass.hpp"
#include "preprocessing.hpp"

namespace mf = marionette::fusion;

namespace {

constexpr double pi = 3.14159265358979323846;

// Amplitude of the preprocessor's gyro output for a sine of frequency f (Hz) sampled at rate
// (Hz), measured over the last second after the transient.
double gain_at(double cutoff_hz, double f, double rate) {
  mf::preprocess_settings s;
  s.lowpass.gyro_hz = cutoff_hz;
  mf::preprocessor p(s);
  const int n = static_cast<int>(6.0 * rate);
  double peak = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    mf::vec3 gyro{std::sin(2 * pi * f * t), 0, 0}, accel{0, 0, 9.81}, mag{};
    p.process(gyro, accel, mag, false, std::nan(""), i == 0 ? 0.0 : 1.0 / rate);
    if (t >= 5.0) peak = std::max(peak, std::abs(gyro[0]));
  }
  return peak;
}

}  // namespace

TEST(FusionLowpass, CutoffHoldsAtTwoSampleRates) {
  for (double rate : {100.0, 1000.0}) {
    SCOPED_TRACE(rate);
    EXPECT_NEAR(gain_at(5.0, 5.0, rate), std::sqrt(0.5), 0.01);  // -3 dB at the cut-off
    EXPECT_NEAR(gain_at(5.0, 0.5, rate), 1.0, 0.01);             // passes a tenth of it
    EXPECT_LT(gain_at(5.0, 25.0, rate), 0.045);                  // -40 dB/decade above
  }
}

TEST(FusionLowpass, StartsInSteadyStateAndKeepsDc) {
  mf::lowpass_filter<2> f;
  f.configure(mf::butterworth_coefficients(2.0, 0.01));
  for (int i = 0; i < 100; ++i) {
    const auto y = f.step({3.0, -1.0});
    EXPECT_NEAR(y[0], 3.0, 1e-12);
    EXPECT_NEAR(y[1], -1.0, 1e-12);
  }
}

TEST(FusionLowpass, WarmupAveragesTheFirstSamples) {
  mf::lowpass_filter<1> f;
  f.configure(mf::butterworth_coefficients(1.0, 0.01), 4);
  EXPECT_DOUBLE_EQ(f.step({1.0})[0], 1.0);
  EXPECT_DOUBLE_EQ(f.step({3.0})[0], 2.0);
  EXPECT_DOUBLE_EQ(f.step({5.0})[0], 3.0);
  EXPECT_DOUBLE_EQ(f.step({7.0})[0], 4.0);  // primed at the mean of the four
  EXPECT_TRUE(f.primed());
}

TEST(FusionLowpass, CutoffAtOrAboveNyquistPassesThrough) {
  EXPECT_TRUE(mf::butterworth_coefficients(60.0, 0.01).pass_through);
  EXPECT_TRUE(mf::butterworth_coefficients(0.0, 0.01).pass_through);
  EXPECT_FALSE(mf::butterworth_coefficients(40.0, 0.01).pass_through);
}

TEST(FusionCalibration, AppliesOffsetsMatricesAndTemperature) {
  mf::preprocess_settings s;
  s.calibration.gyro_offset = {0.01, 0.02, 0.03};
  s.calibration.gyro_temperature_coeff = {0.001, 0.0, -0.001};
  s.calibration.gyro_temperature_ref = 20.0;
  s.calibration.accel_offset = {0.1, 0.0, 0.0};
  s.calibration.accel_matrix = {2, 0, 0, 0, 1, 0, 0, 0, 0.5};
  s.calibration.mag_offset = {10, -5, 0};
  s.calibration.mag_matrix = {0, 1, 0, 1, 0, 0, 0, 0, 1};  // swaps x and y
  mf::preprocessor p(s);
  mf::vec3 gyro{0.01, 0.02, 0.03}, accel{1.1, 2.0, 4.0}, mag{11, -3, 7};
  p.process(gyro, accel, mag, true, 30.0, 0.0);
  EXPECT_NEAR(gyro[0], -0.01, 1e-12);  // 0.01 - (0.01 + 0.001 * 10)
  EXPECT_NEAR(gyro[1], 0.0, 1e-12);
  EXPECT_NEAR(gyro[2], 0.01, 1e-12);  // 0.03 - (0.03 - 0.01)
  EXPECT_NEAR(accel[0], 2.0, 1e-12);
  EXPECT_NEAR(accel[1], 2.0, 1e-12);
  EXPECT_NEAR(accel[2], 2.0, 1e-12);
  EXPECT_NEAR(mag[0], 2.0, 1e-12);
  EXPECT_NEAR(mag[1], 1.0, 1e-12);
  EXPECT_NEAR(mag[2], 7.0, 1e-12);
  // Without a temperature the offset alone applies.
  gyro = {0.01, 0.02, 0.03};
  p.process(gyro, accel, mag, false, std::nan(""), 0.01);
  EXPECT_NEAR(gyro[0], 0.0, 1e-12);
}

TEST(FusionLowpass, PeriodTrackerRefusesImplausiblyShortIntervals) {
  mf::sample_period_tracker t;
  EXPECT_TRUE(t.update(0.01));
  for (int i = 0; i < 1000; ++i) EXPECT_FALSE(t.update(1e-27));  // a clock fault (found by fuzzing)
  EXPECT_FALSE(t.update(0.5 * mf::sample_period_tracker::min_period));
  EXPECT_DOUBLE_EQ(t.period(), 0.01);
}

TEST(FusionLowpass, PeriodTrackerIgnoresJitterAndGaps) {
  mf::sample_period_tracker t(0.02);
  EXPECT_TRUE(t.update(0.0035));
  int recomputed = 0;
  for (int i = 0; i < 1000; ++i) recomputed += t.update(i % 2 ? 0.0034 : 0.0036);
  EXPECT_EQ(recomputed, 0);
  EXPECT_FALSE(t.update(1.0));  // a gap is not a new rate
  EXPECT_NEAR(t.period(), 0.0035, 1e-4);
  for (int i = 0; i < 2000; ++i) recomputed += t.update(0.01);
  EXPECT_GE(recomputed, 1);
  EXPECT_NEAR(t.period(), 0.01, 0.0003);
}
