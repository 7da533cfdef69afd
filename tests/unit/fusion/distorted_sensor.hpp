// The synthetic sensor (plugins/sensor) with every distortion the calibration procedures estimate,
// noise on and seeded, and recordings of its calibration scripts for the calibration tests.
#pragma once

#include <marionette/plugin.h>

#include <cstdint>
#include <string>
#include <vector>

#include "quaternion.hpp"
#include "sensor/calibration_trajectory.hpp"
#include "sensor/synthetic_imu.hpp"

namespace marionette::fusion::testing {

// The vector operators, for tests that name them through this namespace.
using fusion::operator+;
using fusion::operator-;
using fusion::operator*;

// Hard iron of about 60 % of the field, a symmetric soft iron of up to 12 % (det 1.03, so the
// field the sensor sees is |B| det^(1/3)), an accelerometer offset of 2-3 % of g and gains off by
// up to 2 %, a gyro bias of 0.6 deg/s on x. Noise at the synthetic sensor's defaults (0.003 rad/s,
// 0.02 m/s^2, 0.3 uT per sample).
inline sensor::synthetic_imu_settings distorted_sensor(uint32_t seed) {
  sensor::synthetic_imu_settings s;
  s.seed = seed;
  s.mag_offset = {12.0, -18.0, 20.0};
  s.mag_matrix << 1.12, 0.06, -0.04, 0.06, 0.93, 0.05, -0.04, 0.05, 1.00;
  s.accel_bias = {0.25, -0.18, 0.30};
  s.accel_scale = {1.02, 0.985, 1.01};
  s.gyro_bias = {0.0105, -0.0075, 0.006};
  return s;
}

// One cycle of a calibration script read by the sensor at rate Hz, times from t0.
inline std::vector<mar_imu_sample> record(const std::string& script,
                                          const sensor::synthetic_imu_settings& settings, double rate = 100.0,
                                          double t0 = 0.0) {
  const sensor::calibration_trajectory trajectory(script);
  sensor::synthetic_imu imu(settings);
  std::vector<mar_imu_sample> samples;
  const auto n = static_cast<uint64_t>(trajectory.duration() * rate);
  samples.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate;
    samples.push_back(imu.read(trajectory.at(t), t0 + t, i));
  }
  return samples;
}

inline vec3 to_vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline quat to_quat(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

}  // namespace marionette::fusion::testing
