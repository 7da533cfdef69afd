#include <gtest/gtest.h>

#include <cmath>

#include "robust_filter.hpp"
#include "synthetic_motion.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

namespace {
constexpr double dt = 0.01;
}

TEST(FusionRobustFilter, ConvergesAtRestToTheRightEnuOrientationWithMagnetometer) {
  mf::robust_filter f;
  synthetic_imu imu(11, 0.002, 0.02, 0.2);
  const mf::quat truth = from_euler_deg(20, -10, 60);
  for (int i = 0; i < 1000; ++i) {
    const auto s = imu.at(truth);
    f.update(s.gyro, s.accel, &s.mag, i == 0 ? 0.0 : dt);
  }
  EXPECT_LT(total_error_deg(f.orientation(), truth), 0.3);
  EXPECT_NEAR(mf::norm(f.orientation()), 1.0, 1e-12);
  EXPECT_TRUE(f.at_rest());
}

TEST(FusionRobustFilter, ConvergesAtRestWithoutMagnetometerInInclination) {
  mf::robust_filter f;
  synthetic_imu imu(12, 0.002, 0.02);
  const mf::quat truth = from_euler_deg(-35, 25, -150);
  for (int i = 0; i < 1000; ++i) {
    const auto s = imu.at(truth);
    f.update(s.gyro, s.accel, nullptr, i == 0 ? 0.0 : dt);
  }
  EXPECT_LT(inclination_error_deg(f.orientation(), truth), 0.3);
  EXPECT_FALSE(f.mag_used());
}

TEST(FusionRobustFilter, KnownRotationAboutEachAxisIntegratesExactly) {
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(axis);
    mf::robust_filter f;
    mf::vec3 rate{};
    rate[axis] = 90.0 * mf::deg_to_rad;
    // No accelerometer (zero reading) and no magnetometer: gyro integration alone.
    f.update({0, 0, 0}, {0, 0, 0}, nullptr, 0.0);
    for (int i = 0; i < 100; ++i) f.update(rate, {0, 0, 0}, nullptr, dt);
    const mf::quat q = f.orientation();
    EXPECT_NEAR(2.0 * std::acos(std::min(1.0, std::abs(q.w))) * mf::rad_to_deg, 90.0, 1e-9);
    const double parts[3] = {q.x, q.y, q.z};
    EXPECT_NEAR(parts[axis], std::sin(45.0 * mf::deg_to_rad), 1e-12);
  }
}

TEST(FusionRobustFilter, TracksARotationWithAllSensors) {
  // 40 s of a tilted sensor turning about the vertical at 45 deg/s, with noise.
  mf::robust_filter f;
  synthetic_imu imu(13, 0.003, 0.05, 0.3);
  mf::quat truth = from_euler_deg(15, 10, 0);
  const mf::vec3 earth_rate{0, 0, 45.0 * mf::deg_to_rad};
  double worst = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const mf::vec3 body_rate = mf::rotate(mf::conjugate(truth), earth_rate);
    truth = mf::normalized(truth * mf::from_rotation_vector(body_rate, dt));
    const auto s = imu.at(truth, body_rate);
    f.update(s.gyro, s.accel, &s.mag, i == 0 ? 0.0 : dt);
    if (i > 1000) worst = std::max(worst, total_error_deg(f.orientation(), truth));
  }
  EXPECT_LT(worst, 1.0);
}

TEST(FusionRobustFilter, KeepsUnitNormUnderRandomInput) {
  mf::robust_filter f;
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 3.0);
  for (int i = 0; i < 20000; ++i) {
    const mf::vec3 gyro{n(rng), n(rng), n(rng)}, accel{n(rng), n(rng), 9.81 + n(rng)},
        mag{n(rng) * 10, 20, -40};
    f.update(gyro, accel, &mag, i == 0 ? 0.0 : dt);
    ASSERT_NEAR(mf::norm(f.orientation()), 1.0, 1e-9) << i;
  }
}

TEST(FusionRobustFilter, ConstantInputDoesNotDiverge) {
  mf::robust_filter f;
  synthetic_imu imu(14);
  const mf::quat truth = from_euler_deg(0, 30, 45);
  const auto s = imu.at(truth);
  for (int i = 0; i < 60000; ++i) {  // 10 minutes
    f.update(s.gyro, s.accel, &s.mag, i == 0 ? 0.0 : dt);
    ASSERT_TRUE(std::isfinite(f.orientation().w));
  }
  EXPECT_LT(total_error_deg(f.orientation(), truth), 0.05);
  EXPECT_LT(mf::norm(f.gyro_bias()), 1e-6);
}

TEST(FusionRobustFilter, ImplausiblyShortPeriodsAreClampedNotTrusted) {
  // Sample times 1e-27 s apart (found by the engine fuzzer) once made the filter's warm-up
  // counts overflow; the period is now held to the range the filters are tuned for.
  mf::robust_filter f;
  synthetic_imu imu(16);
  const mf::quat truth = from_euler_deg(0, 10, 20);
  const auto s = imu.at(truth);
  for (int i = 0; i < 500; ++i) {
    f.update(s.gyro, s.accel, &s.mag, i == 0 ? 0.0 : 1e-27);
    ASSERT_TRUE(std::isfinite(f.orientation().w));
  }
  for (int i = 0; i < 3000; ++i) f.update(s.gyro, s.accel, &s.mag, dt);
  EXPECT_LT(total_error_deg(f.orientation(), truth), 1.0);
}

TEST(FusionRobustFilter, BiasConvergesToAnInjectedOffsetAtRest) {
  mf::robust_filter f;
  synthetic_imu imu(15, 0.005, 0.05, 0.3);
  const mf::quat truth = from_euler_deg(10, -20, 200);
  const mf::vec3 bias{0.01, -0.015, 0.02};  // rad/s: 0.57, -0.86, 1.15 deg/s
  for (int i = 0; i < 2000; ++i) {
    const auto s = imu.at(truth, {}, bias);
    f.update(s.gyro, s.accel, &s.mag, i == 0 ? 0.0 : dt);
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.gyro_bias()[k], bias[k], 0.02 * mf::deg_to_rad) << k;
  EXPECT_LT(f.gyro_bias_sigma(), 0.05 * mf::deg_to_rad);
  // With the bias removed, the heading does not drift over a further minute at rest.
  const mf::quat before = f.orientation();
  for (int i = 0; i < 6000; ++i) {
    const auto s = imu.at(truth, {}, bias);
    f.update(s.gyro, s.accel, &s.mag, dt);
  }
  EXPECT_LT(total_error_deg(f.orientation(), before), 0.1);
}

TEST(FusionRobustFilter, BiasIsEstimatedInMotionToo) {
  // Turning continuously (never at rest): the horizontal bias is observable from gravity.
  mf::robust_filter f;
  synthetic_imu imu(16, 0.003, 0.05, 0.3);
  const mf::vec3 bias{0.008, -0.006, 0.0};
  mf::quat truth = from_euler_deg(0, 0, 0);
  for (int i = 0; i < 30000; ++i) {
    const double t = i * dt;
    const mf::vec3 rate{0.6 * std::sin(0.5 * t), 0.6 * std::cos(0.37 * t), 0.5};
    truth = mf::normalized(truth * mf::from_rotation_vector(rate, dt));
    const auto s = imu.at(truth, rate, bias);
    f.update(s.gyro, s.accel, nullptr, i == 0 ? 0.0 : dt);
    ASSERT_FALSE(f.at_rest());
  }
  EXPECT_NEAR(mf::norm(f.gyro_bias() - bias), 0.0, 0.1 * mf::deg_to_rad);
}

TEST(FusionRobustFilter, MagnetStepIsDetectedAndDoesNotTiltInclination) {
  mf::robust_filter f;
  synthetic_imu imu(17, 0.002, 0.02, 0.2);
  mf::quat truth = from_euler_deg(5, -8, 0);
  const mf::vec3 turn{0, 0, 40.0 * mf::deg_to_rad};
  int i = 0;
  auto step = [&](const mf::vec3& earth_rate, const mf::vec3& field_offset) {
    const mf::vec3 body_rate = mf::rotate(mf::conjugate(truth), earth_rate);
    truth = mf::normalized(truth * mf::from_rotation_vector(body_rate, dt));
    const auto s = imu.at(truth, body_rate, {}, field_offset);
    f.update(s.gyro, s.accel, &s.mag, i++ == 0 ? 0.0 : dt);
  };
  // Turning for 15 s lets the filter learn the undisturbed field as its reference.
  for (int k = 0; k < 1500; ++k) step(turn, {});
  for (int k = 0; k < 500; ++k) step({}, {});
  ASSERT_FALSE(f.mag_disturbed());
  ASSERT_GT(f.mag_state().reference_norm(), 40.0);
  const mf::quat before = f.orientation();
  // A magnet brings 25 uT toward east (norm +15 %, dip -12 degrees).
  int detected_after = -1;
  double worst_inclination = 0.0, worst_heading = 0.0;
  for (int k = 0; k < 1000; ++k) {
    step({}, {25, 0, 0});
    if (detected_after < 0 && f.mag_disturbed()) detected_after = k;
    worst_inclination = std::max(worst_inclination, inclination_error_deg(f.orientation(), truth));
    worst_heading = std::max(worst_heading, heading_error_deg(f.orientation(), before));
  }
  EXPECT_GE(detected_after, 0);
  EXPECT_LT(detected_after, 20);  // within 0.2 s
  EXPECT_LT(worst_inclination, 0.2);
  EXPECT_LT(worst_heading, 0.5);
  EXPECT_FALSE(f.mag_used());
  // The magnet goes away: the disturbance ends and the field is used again.
  for (int k = 0; k < 200; ++k) step({}, {});
  EXPECT_FALSE(f.mag_disturbed());
  EXPECT_TRUE(f.mag_used());
  EXPECT_LT(total_error_deg(f.orientation(), truth), 0.5);
}

TEST(FusionRobustFilter, LastingFieldChangeIsRelearnedWhileMoving) {
  mf::robust_filter f;
  synthetic_imu imu(18, 0.002, 0.02, 0.2);
  mf::quat truth;
  const mf::vec3 turn{0, 0, 40.0 * mf::deg_to_rad};
  int i = 0;
  for (int k = 0; k < 4500; ++k) {
    const mf::vec3 body_rate = mf::rotate(mf::conjugate(truth), turn);
    truth = mf::normalized(truth * mf::from_rotation_vector(body_rate, dt));
    // After 15 s the sensor is in a new place whose field is 30 % weaker (the same direction).
    const mf::vec3 offset = k < 1500 ? mf::vec3{} : -0.3 * earth_field;
    const auto s = imu.at(truth, body_rate, {}, offset);
    f.update(s.gyro, s.accel, &s.mag, i++ == 0 ? 0.0 : dt);
    if (k == 1600) {
      EXPECT_TRUE(f.mag_disturbed());
    }
  }
  EXPECT_FALSE(f.mag_disturbed());
  EXPECT_NEAR(f.mag_state().reference_norm(), 0.7 * mf::norm(earth_field), 1.0);
}

TEST(FusionRobustFilter, SampleRateDoesNotChangeTheBehaviour) {
  // The same 20 s at 100 Hz and at 400 Hz end at the same orientation and bias.
  auto run = [](double rate) {
    mf::robust_filter f;
    synthetic_imu imu(19);
    const mf::quat truth = from_euler_deg(10, 10, 10);
    const mf::vec3 bias{0.01, 0.0, -0.01};
    const int n = static_cast<int>(20 * rate);
    for (int i = 0; i < n; ++i) {
      const auto s = imu.at(truth, {}, bias);
      f.update(s.gyro, s.accel, &s.mag, i == 0 ? 0.0 : 1.0 / rate);
    }
    return std::pair{f.orientation(), f.gyro_bias()};
  };
  const auto [q100, b100] = run(100.0);
  const auto [q400, b400] = run(400.0);
  EXPECT_LT(total_error_deg(q100, q400), 0.05);
  EXPECT_LT(mf::norm(b100 - b400), 0.01 * mf::deg_to_rad);
}
