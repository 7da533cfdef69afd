// Synthetic IMU samples from a known orientation: the accelerometer and magnetometer readings a
// perfect sensor with orientation q (sensor -> ENU) would give, plus optional noise.
#pragma once

#include <random>

#include "broad_metric.hpp"
#include "quaternion.hpp"

namespace marionette::fusion::testing {

// The vector operators, for tests that name them through this namespace.
using fusion::operator+;
using fusion::operator-;
using fusion::operator*;

inline constexpr double g = 9.81;
// Earth field in ENU: 20 uT toward north, 40 uT downward (about 63 degrees of dip).
inline const vec3 earth_field{0.0, 20.0, -40.0};

struct synthetic_sample {
  vec3 gyro, accel, mag;
};

class synthetic_imu {
 public:
  explicit synthetic_imu(unsigned seed = 1, double gyro_noise = 0.0, double accel_noise = 0.0,
                         double mag_noise = 0.0)
      : rng_(seed), gyro_noise_(gyro_noise), accel_noise_(accel_noise), mag_noise_(mag_noise) {}

  // The reading at orientation q with body rate omega (rad/s), gyro bias added, extra earth-frame
  // field disturbance added to the magnetometer.
  synthetic_sample at(const quat& q, const vec3& omega = {}, const vec3& bias = {},
                      const vec3& field_offset = {}) {
    const quat inv = conjugate(q);
    synthetic_sample s;
    s.gyro = omega + bias + noise(gyro_noise_);
    s.accel = rotate(inv, vec3{0.0, 0.0, g}) + noise(accel_noise_);
    s.mag = rotate(inv, earth_field + field_offset) + noise(mag_noise_);
    return s;
  }

 private:
  vec3 noise(double sigma) {
    if (sigma <= 0.0) return {};
    std::normal_distribution<double> n(0.0, sigma);
    return {n(rng_), n(rng_), n(rng_)};
  }
  std::mt19937 rng_;
  double gyro_noise_, accel_noise_, mag_noise_;
};

// Orientation from roll, pitch, yaw in degrees (aerospace ZYX).
inline quat from_euler_deg(double roll, double pitch, double yaw) {
  return about_z(yaw * deg_to_rad) *
         quat{std::cos(0.5 * pitch * deg_to_rad), 0, std::sin(0.5 * pitch * deg_to_rad), 0} *
         quat{std::cos(0.5 * roll * deg_to_rad), std::sin(0.5 * roll * deg_to_rad), 0, 0};
}

inline double total_error_deg(const quat& a, const quat& b) { return broad_error(a, b).total * rad_to_deg; }
inline double inclination_error_deg(const quat& a, const quat& b) {
  return broad_error(a, b).inclination * rad_to_deg;
}
inline double heading_error_deg(const quat& a, const quat& b) {
  return broad_error(a, b).heading * rad_to_deg;
}

}  // namespace marionette::fusion::testing
