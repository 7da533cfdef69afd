// One sample of hand motion as the recognizer reads it, from the fusion stage's mar_motion_sample
// or from a row of a labelled gesture CSV (DESIGN 7.3). Fields that the source lacks are NaN.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <marionette/plugin.h>

namespace marionette::recognizer {

inline constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();
inline constexpr double standard_gravity = 9.80665;  // m/s^2

using vec3 = std::array<double, 3>;
inline constexpr vec3 nan3{not_a_number, not_a_number, not_a_number};

inline bool known(const vec3& v) { return !std::isnan(v[0]) && !std::isnan(v[1]) && !std::isnan(v[2]); }
inline double norm(const vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// A plain value; thread-safe to read.
struct motion_frame {
  double t = 0.0;
  vec3 accel = nan3;              // specific force, gravity included, sensor frame, m/s^2
  vec3 gyro = nan3;               // angular rate, rad/s
  vec3 mag = nan3;                // magnetic field, uT
  vec3 linear_accel = nan3;       // gravity-free acceleration, earth frame, m/s^2 (eq 12)
  vec3 linear_accel_body = nan3;  // gravity-free acceleration, sensor frame, m/s^2
  vec3 euler = nan3;              // roll, pitch, yaw, rad
  std::vector<double> extra;      // channels of a labelled file with no known meaning, as they are
  uint32_t buttons = 0, pressed = 0, released = 0;
};

// The frame the recognizer reads from the fusion stage's output.
inline motion_frame frame_from_motion(const mar_motion_sample& s) {
  motion_frame f;
  f.t = s.t;
  for (int k = 0; k < 3; ++k) {
    f.accel[k] = s.imu.accel[k];
    f.gyro[k] = s.imu.gyro[k];
    f.mag[k] = s.imu.mag[k];
    f.linear_accel[k] = s.linear_accel[k];
    f.linear_accel_body[k] = s.linear_accel_body[k];
    f.euler[k] = s.euler[k];
  }
  f.buttons = s.imu.buttons;
  f.pressed = s.imu.pressed;
  f.released = s.imu.released;
  return f;
}

}  // namespace marionette::recognizer
