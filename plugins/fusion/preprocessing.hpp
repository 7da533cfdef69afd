// Preprocessing of raw samples (paper section 4.1): calibration, then low-pass filtering.
// Calibration: gyro offset (optionally linear in temperature), accelerometer and magnetometer
// offset plus a 3x3 matrix (hard and soft iron for the magnetometer): v = M (raw - offset).
// The low-pass filters are configured by a cut-off in Hz and follow the sample period measured
// from the sample times, so the cut-off holds at any rate. Not thread-safe: one per stage.
#pragma once

#include <array>

#include "lowpass.hpp"
#include "quaternion.hpp"

namespace marionette::fusion {

using matrix3 = std::array<double, 9>;  // row-major
inline constexpr matrix3 identity3{1, 0, 0, 0, 1, 0, 0, 0, 1};

struct calibration_settings {
  vec3 gyro_offset{};                  // rad/s, subtracted
  vec3 gyro_temperature_coeff{};       // rad/s per degree C: offset += coeff (T - reference)
  double gyro_temperature_ref = 25.0;  // degrees C
  vec3 accel_offset{};                 // m/s^2
  matrix3 accel_matrix = identity3;    // scale and misalignment
  vec3 mag_offset{};                   // uT, hard iron
  matrix3 mag_matrix = identity3;      // soft iron
};

struct lowpass_settings {
  double gyro_hz = 0.0;  // cut-off, Hz; 0 = off (the filters add lag; orientation needs none)
  double accel_hz = 0.0;
  double mag_hz = 0.0;
};

struct preprocess_settings {
  calibration_settings calibration;
  lowpass_settings lowpass;
};

class preprocessor {
 public:
  explicit preprocessor(const preprocess_settings& settings = {});

  // Calibrates and filters gyro, accel, mag in place. temperature: NaN when unknown; dt: time
  // since the previous sample (s), <= 0 for the first; has_mag: whether mag holds a measurement.
  void process(vec3& gyro, vec3& accel, vec3& mag, bool has_mag, double temperature, double dt);
  // Calibration alone (no state).
  static vec3 calibrate(const vec3& raw, const vec3& offset, const matrix3& m);
  const preprocess_settings& settings() const { return settings_; }
  double sample_period() const { return period_.period(); }
  void reset();

 private:
  void configure(double ts);

  preprocess_settings settings_;
  bool identity_accel_ = true, identity_mag_ = true, filtering_ = false;
  sample_period_tracker period_{0.005};
  lowpass_filter<3> gyro_lp_, accel_lp_, mag_lp_;
};

}  // namespace marionette::fusion
