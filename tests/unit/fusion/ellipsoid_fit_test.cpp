// The magnetometer calibration on the distorted synthetic sensor: hard and soft iron recovered
// from a tumble, and the refusals (poor coverage, not an ellipsoid, too few samples, a field out
// of range) with their reasons.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <random>

#include "distorted_sensor.hpp"
#include "ellipsoid_fit.hpp"
#include "fusion_params.hpp"
#include "mag_calibration.hpp"
#include "sphere_coverage.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

namespace {

Eigen::Matrix3d to_eigen(const mf::matrix3& m) {
  Eigen::Matrix3d e;
  e << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return e;
}

mf::ellipsoid_fit_result calibrate(const std::string& script,
                                   const marionette::sensor::synthetic_imu_settings& s,
                                   mf::mag_calibration* procedure = nullptr) {
  mf::mag_calibration local;
  mf::mag_calibration& p = procedure ? *procedure : local;
  for (const mar_imu_sample& sample : record(script, s)) p.add(sample);
  return p.finish();
}

}  // namespace

// The figures: a tumble of 40 s with 0.3 uT of noise.
TEST(FusionMagCalibration, TumbleRecoversHardAndSoftIron) {
  const auto sensor = distorted_sensor(31);
  mf::mag_calibration procedure;
  const mf::ellipsoid_fit_result r = calibrate("tumble", sensor, &procedure);
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.reason, "");
  EXPECT_EQ(procedure.state(), mf::calibration_state::done);

  const double b = sensor.earth_field.norm();
  const double offset_error =
      (Eigen::Vector3d(r.offset[0], r.offset[1], r.offset[2]) - sensor.mag_offset).norm() / b;
  // The fit keeps det M = 1, so the field it reports is the one the distorted sensor sees on
  // average: |B| det(D)^(1/3).
  const double field_true = b * std::cbrt(sensor.mag_matrix.determinant());
  const double field_error = std::abs(r.field_ut - field_true) / field_true;
  // M D is the identity up to scale when D is symmetric.
  const Eigen::Matrix3d md = to_eigen(r.matrix) * sensor.mag_matrix;
  const double soft_error =
      (md / std::cbrt(md.determinant()) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  std::printf(
      "[ figures  ] mag: offset error %.3f %% of |B|, field error %.3f %%, soft iron max |M D / k - I| %.4f, "
      "coverage %.2f, residual %.4f, %zu of %zu samples kept\n",
      100 * offset_error, 100 * field_error, soft_error, r.coverage, r.residual, r.samples, procedure.seen());
  EXPECT_LT(offset_error, 0.01);
  EXPECT_LT(field_error, 0.01);
  EXPECT_LT(soft_error, 0.01);
  EXPECT_GT(r.coverage, 0.9);
  EXPECT_LT(r.residual, 0.01);
  EXPECT_LE(r.samples, 2000u);
  // The calibrated readings have the fitted norm.
  const auto check = record("tumble", distorted_sensor(32));
  double worst = 0.0;
  for (std::size_t i = 0; i < check.size(); i += 10) {
    const mf::vec3 m =
        mf::preprocessor::calibrate({check[i].mag[0], check[i].mag[1], check[i].mag[2]}, r.offset, r.matrix);
    worst = std::max(worst, std::abs(mf::norm(m) - r.field_ut) / r.field_ut);
  }
  EXPECT_LT(worst, 0.04);  // noise 0.3 uT in 48 uT is 0.6 % per sample: 4 % is > 6 sigma
}

// A level turn sweeps one circle of directions: refused, the user told to turn more.
TEST(FusionMagCalibration, TurnAloneIsRefusedForCoverage) {
  mf::mag_calibration procedure;
  const mf::ellipsoid_fit_result r = calibrate("turn", distorted_sensor(33), &procedure);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(procedure.state(), mf::calibration_state::failed);
  EXPECT_LT(r.coverage, 0.25);
  EXPECT_LT(procedure.coverage().fraction(), 0.25);
  char expected[200];
  std::snprintf(
      expected, sizeof expected,
      "the samples cover %.0f %% of the sphere (at least 60 %% needed): turn the sensor through more "
      "orientations",
      100 * r.coverage);
  EXPECT_EQ(r.reason, expected);
  EXPECT_FALSE(r.to_json().contains("calibration"));
}

// Points on a hyperboloid of one sheet, x^2 + y^2 - z^2 / 4 = r^2 (directions within 63 degrees
// of the equator: most bins covered), are a quadric but not an ellipsoid.
TEST(FusionMagCalibration, HyperboloidIsRefusedAsNotAnEllipsoid) {
  std::vector<mf::vec3> points;
  const double r = 40.0;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 25; ++j) {
      const double phi = 2 * 3.14159265358979 * i / 60.0, z = -80.0 + 160.0 * j / 24.0;
      const double rho = std::sqrt(r * r + z * z / 4.0);
      points.push_back({10.0 + rho * std::cos(phi), -5.0 + rho * std::sin(phi), 3.0 + z});
    }
  const mf::ellipsoid_fit_result fit = mf::fit_ellipsoid(points);
  EXPECT_FALSE(fit.ok);
  EXPECT_FALSE(fit.ellipsoid);
  EXPECT_GE(fit.coverage, 0.6);
  EXPECT_EQ(fit.reason,
            "the samples do not lie on an ellipsoid: keep the sensor away from iron, magnets and cables");
}

TEST(FusionMagCalibration, TooFewSamplesAndFieldOutOfRangeAreRefused) {
  std::vector<mf::vec3> sphere;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 10; ++j) {
      const double phi = 2 * 3.14159265358979 * i / 20.0, z = -0.95 + 1.9 * j / 9.0;
      const double rho = std::sqrt(1 - z * z);
      sphere.push_back({rho * std::cos(phi), rho * std::sin(phi), z});
    }
  std::vector<mf::vec3> few(sphere.begin(), sphere.begin() + 99);
  EXPECT_EQ(mf::fit_ellipsoid(few).reason, "too few samples: 99 (at least 100 needed)");

  std::vector<mf::vec3> strong, weak;
  for (const mf::vec3& v : sphere) {
    strong.push_back(120.0 * v);
    weak.push_back(10.0 * v);
  }
  const mf::ellipsoid_fit_result s = mf::fit_ellipsoid(strong), w = mf::fit_ellipsoid(weak);
  EXPECT_NEAR(s.field_ut, 120.0, 1e-6);
  EXPECT_EQ(s.reason, "the field is 120.0 uT, outside 15..100 uT (the Earth's is 25..65 uT)");
  EXPECT_EQ(w.reason, "the field is 10.0 uT, outside 15..100 uT (the Earth's is 25..65 uT)");
  EXPECT_EQ(mf::fit_ellipsoid(std::vector<mf::vec3>(200, mf::vec3{1, 2, 3})).reason,
            "the samples cover 0 % of the sphere (at least 60 % needed): turn the sensor through more "
            "orientations");
}

// The same field seen through a field that changes while collecting (a magnet brought near for a
// while): the points leave the ellipsoid.
TEST(FusionMagCalibration, ChangingFieldIsRefusedForResidual) {
  auto samples = record("tumble", distorted_sensor(34));
  std::vector<mf::vec3> raw;
  for (std::size_t i = 0; i < samples.size(); i += 2) {
    const double k = (i / 400) % 2 == 0 ? 1.0 : 1.25;  // the field 25 % stronger every other 4 s
    raw.push_back(k * mf::vec3{samples[i].mag[0], samples[i].mag[1], samples[i].mag[2]});
  }
  const mf::ellipsoid_fit_result r = mf::fit_ellipsoid(raw);
  EXPECT_FALSE(r.ok);
  EXPECT_GT(r.residual, 0.05);
  EXPECT_NE(r.reason.find("RMS (at most 5.0 %): the field changed while collecting"), std::string::npos)
      << r.reason;
}

// Memory stays bounded however long the user turns, and a still sensor adds nothing.
TEST(FusionMagCalibration, KeptSamplesAreBoundedAndSpread) {
  mf::mag_calibration_settings settings;
  settings.max_samples = 300;
  mf::mag_calibration procedure(settings);
  const auto still = record("still", distorted_sensor(35));
  for (const auto& s : still) procedure.add(s);
  EXPECT_LT(procedure.samples().size(), 10u);  // 1000 readings within noise of one point
  EXPECT_EQ(procedure.seen(), still.size());
  for (int pass = 0; pass < 3; ++pass)
    for (const auto& s : record("tumble", distorted_sensor(36 + pass))) procedure.add(s);
  EXPECT_LE(procedure.samples().size(), 300u);
  EXPECT_GT(procedure.samples().size(), 100u);
  EXPECT_GT(procedure.separation_ut(), settings.min_separation_ut);
  EXPECT_GT(procedure.progress(), 0.99);
  const mf::ellipsoid_fit_result r = procedure.finish();
  ASSERT_TRUE(r.ok) << r.reason;
  const auto sensor = distorted_sensor(36);
  EXPECT_LT((Eigen::Vector3d(r.offset[0], r.offset[1], r.offset[2]) - sensor.mag_offset).norm() /
                sensor.earth_field.norm(),
            0.01);
}

TEST(FusionMagCalibration, ResultMergesIntoTheFusionParams) {
  const mf::ellipsoid_fit_result r = calibrate("tumble", distorted_sensor(37));
  ASSERT_TRUE(r.ok) << r.reason;
  const nlohmann::json j = r.to_json();
  EXPECT_EQ(j["ok"], true);
  EXPECT_EQ(j["quality"]["samples"], r.samples);
  EXPECT_DOUBLE_EQ(j["quality"]["field_ut"].get<double>(), r.field_ut);
  const mf::fusion_settings parsed = mf::parse_fusion_params({{"calibration", j["calibration"]}});
  EXPECT_EQ(parsed.preprocess.calibration.mag_offset, r.offset);
  EXPECT_EQ(parsed.preprocess.calibration.mag_matrix, r.matrix);
  EXPECT_EQ(j["calibration"].size(), 2u);
}

TEST(FusionSphereCoverage, BinsAreEqualAreaAndNumberedBandMajor) {
  mf::sphere_coverage bins;
  EXPECT_EQ(bins.counts().size(), 80u);
  EXPECT_EQ(bins.bin_of({0, 0, -1}), 5);  // band 0, longitude 0 falls in sector 5 of 10
  EXPECT_EQ(bins.bin_of({0, 0, 1}), 75);
  EXPECT_EQ(bins.bin_of({-1, -1e-9, 0.1}), 40);  // z 0.1 is band 4; longitude just above -pi
  EXPECT_EQ(bins.bin_of({0, 0, 0}), -1);
  EXPECT_EQ(bins.add({0, 0, 0}), -1);
  // Uniform random directions fill the bins evenly: each holds about 1/80 of them.
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  const int count = 80000;
  for (int i = 0; i < count; ++i) bins.add({n(rng), n(rng), n(rng)});
  EXPECT_DOUBLE_EQ(bins.fraction(), 1.0);
  for (uint32_t c : bins.counts()) EXPECT_NEAR(c, count / 80.0, 5 * std::sqrt(count / 80.0));
  const nlohmann::json j = bins.to_json();
  EXPECT_EQ(j["bands"], 8);
  EXPECT_EQ(j["sectors"], 10);
  EXPECT_EQ(j["counts"].size(), 80u);
  ASSERT_EQ(j["directions"].size(), 80u);
  // Each bin's middle falls in that bin.
  for (int bin = 0; bin < 80; ++bin) {
    const mf::vec3 d = bins.direction_of(bin);
    EXPECT_NEAR(mf::norm(d), 1.0, 1e-12);
    EXPECT_EQ(bins.bin_of(d), bin);
    EXPECT_EQ(j["directions"][bin], (nlohmann::json{d[0], d[1], d[2]}));
  }
  bins.clear();
  EXPECT_EQ(bins.fraction(), 0.0);
}
