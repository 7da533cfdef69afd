#include <gtest/gtest.h>

#include <cmath>

#include "paper_filter.hpp"
#include "synthetic_motion.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

namespace {

mf::paper_settings aligned(double kp, double ki) { return {kp, ki, mf::paper_init::aligned}; }

}  // namespace

// One step of equations 1 to 10 worked by hand. Start: q = identity (first sample: gravity on +z,
// field along +x = magnetic north of the north-west-up frame).
// Step: a = (0, 1, 1)/√2, m = (0, 1, 0), ω = (0.1, 0.2, 0.3) rad/s, Δt = 0.01 s, Kp = 0.5, Ki = 0.1.
//  eq 5, 6: H = m = (0, 1, 0), B = (√(0² + 1²), 0, 0) = (1, 0, 0)
//  eq 7:    g = (0, 0, 1);  eq 8: w = (1, 0, 0)
//  eq 9:    a × g = (1/√2, 0, 0), m × w = (0, 0, -1), E = (0.70710678, 0, -1)
//  eq 10:   J = E Δt = (0.0070710678, 0, -0.01), U = 0.5 E + 0.1 J = (0.35426050, 0, -0.501)
//  ω + U = (0.45426050, 0.2, -0.201)
//  eq 2, 3: q = (1, 0, 0, 0) + ½ (0, ω + U) Δt = (1, 0.0022713025, 0.001, -0.001005)
//  normalised: |q|² = 1.0000071688, q = (0.99999642, 0.0022712943, 0.00099999642, -0.0010049964)
TEST(FusionPaperFilter, MatchesAHandComputedStepOfEquations1To10) {
  mf::paper_filter p(aligned(0.5, 0.1));
  const mf::vec3 north{25, 0, 0};
  p.update({0, 0, 0}, {0, 0, 9.81}, &north, 0.0);
  ASSERT_TRUE(p.initialised());
  EXPECT_NEAR(p.orientation_nwu().w, 1.0, 1e-12);
  EXPECT_NEAR(
      std::abs(p.orientation_nwu().x) + std::abs(p.orientation_nwu().y) + std::abs(p.orientation_nwu().z),
      0.0, 1e-12);

  const mf::vec3 m{0, 3, 0};  // normalised by the filter
  p.update({0.1, 0.2, 0.3}, {0, 2, 2}, &m, 0.01);
  const mf::quat q = p.orientation_nwu();
  EXPECT_NEAR(q.w, 0.99999642, 1e-8);
  EXPECT_NEAR(q.x, 0.0022712943, 1e-9);
  EXPECT_NEAR(q.y, 0.00099999642, 1e-9);
  EXPECT_NEAR(q.z, -0.0010049964, 1e-9);
  EXPECT_NEAR(p.integral()[0], 0.0070710678, 1e-9);
  EXPECT_NEAR(p.integral()[1], 0.0, 1e-12);
  EXPECT_NEAR(p.integral()[2], -0.01, 1e-12);
}

TEST(FusionPaperFilter, EquationStepsByThemselves) {
  const mf::quat q = from_euler_deg(10, 20, 30);
  // eq 7 is the third row of the rotation matrix: the earth's z axis seen in the body frame.
  const mf::vec3 g = mf::paper_filter::estimated_gravity(q);
  const mf::vec3 expect = mf::rotate(mf::conjugate(q), {0, 0, 1});
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(g[i], expect[i], 1e-12);
  // eq 5, 6 then 8: the field folded onto x and back into the body frame keeps its angle to gravity.
  const mf::vec3 m = mf::rotate(mf::conjugate(q), {0.3, 0.4, -0.8});
  const mf::vec3 b = mf::paper_filter::reference_field(q, m);
  EXPECT_NEAR(b[0], 0.5, 1e-12);
  EXPECT_NEAR(b[1], 0.0, 1e-12);
  EXPECT_NEAR(b[2], -0.8, 1e-12);
  const mf::vec3 w = mf::paper_filter::estimated_field(q, b);
  EXPECT_NEAR(mf::dot(w, g), mf::dot(m, g), 1e-12);
  EXPECT_NEAR(mf::norm(w), mf::norm(m), 1e-12);
}

TEST(FusionPaperFilter, ReferenceInitialisationIsTheReferenceRunsConstruction) {
  // Gravity on +z and the field along +x: columns south = -x, east = -y, up = z, i.e. a half turn
  // about z, read as the quaternion.
  const mf::vec3 mag{30, 0, -20};
  const mf::quat q = mf::paper_filter::reference_initial({0, 0, 9.81}, &mag);
  EXPECT_NEAR(std::abs(q.z), 1.0, 1e-12);
  EXPECT_NEAR(q.w, 0.0, 1e-12);
}

TEST(FusionPaperFilter, ConvergesAtRestToTheRightEnuOrientation) {
  // The heading converges slowly: its error term is scaled by the horizontal share of the unit
  // field (0.45 here), so a larger K_p keeps the test short.
  mf::paper_filter f(aligned(2.0, 0.0));
  synthetic_imu imu(3, 0.002, 0.02, 0.2);
  // The first sample is from another orientation (60 degrees of heading and 25 of tilt away).
  const auto first = imu.at(from_euler_deg(0, 0, 0));
  f.update(first.gyro, first.accel, &first.mag, 0.0);
  const mf::quat truth = from_euler_deg(20, -10, 60);
  ASSERT_GT(total_error_deg(f.orientation_enu(), truth), 50.0);
  for (int i = 0; i < 6000; ++i) {
    const auto s = imu.at(truth);
    f.update(s.gyro, s.accel, &s.mag, 0.01);
  }
  EXPECT_LT(total_error_deg(f.orientation_enu(), truth), 0.5);
}

TEST(FusionPaperFilter, ConvergesWithoutMagnetometerInInclination) {
  mf::paper_filter f(aligned(0.5, 0.0));
  synthetic_imu imu(4, 0.002, 0.02);
  const mf::quat truth = from_euler_deg(-30, 15, 100);
  // Start from a wrong tilt: the first sample is level.
  f.update({0, 0, 0}, {0, 0, 9.81}, nullptr, 0.0);
  for (int i = 0; i < 3000; ++i) {
    const auto s = imu.at(truth);
    f.update(s.gyro, s.accel, nullptr, 0.01);
  }
  EXPECT_LT(inclination_error_deg(f.orientation_enu(), truth), 0.5);
}

TEST(FusionPaperFilter, KnownRotationAboutEachAxisIntegrates) {
  for (int axis = 0; axis < 3; ++axis) {
    SCOPED_TRACE(axis);
    mf::paper_filter f(aligned(0.0, 0.0));  // no correction: pure integration
    const mf::vec3 north{1, 0, 0};
    f.update({0, 0, 0}, {0, 0, 1}, &north, 0.0);
    mf::vec3 rate{};
    rate[axis] = 90.0 * mf::deg_to_rad;
    for (int i = 0; i < 100; ++i) f.update(rate, {0, 0, 1}, &north, 0.01);
    const mf::quat q = f.orientation_nwu();
    const double angle = 2.0 * std::acos(std::min(1.0, std::abs(q.w))) * mf::rad_to_deg;
    EXPECT_NEAR(angle, 90.0, 0.01);  // first-order integration: a small error per step
    const double axis_part[3] = {q.x, q.y, q.z};
    EXPECT_NEAR(axis_part[axis], std::sin(45.0 * mf::deg_to_rad), 1e-3);
  }
}

TEST(FusionPaperFilter, KeepsUnitNormAndDoesNotDivergeOnConstantInput) {
  mf::paper_filter f({0.5, 0.05});  // K_p / K_i = 10 s for the integral to learn the bias
  synthetic_imu imu(5);
  const mf::quat truth = from_euler_deg(5, 5, -120);
  const mf::vec3 constant_rate{0.001, -0.002, 0.0015};  // an uncorrected bias, constant
  for (int i = 0; i < 60000; ++i) {
    const auto s = imu.at(truth, {}, constant_rate);
    f.update(s.gyro, s.accel, &s.mag, 0.01);
    ASSERT_NEAR(mf::norm(f.orientation_nwu()), 1.0, 1e-12);
  }
  EXPECT_LT(total_error_deg(f.orientation_enu(), truth), 0.05);
  // The integral term has learned the bias: K_i J = -bias.
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(0.05 * f.integral()[i], -constant_rate[i], 1e-5);
}
