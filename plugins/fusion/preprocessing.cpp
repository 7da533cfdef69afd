#include "preprocessing.hpp"

#include <cmath>

namespace marionette::fusion {

preprocessor::preprocessor(const preprocess_settings& settings) : settings_(settings) {
  const calibration_settings& c = settings_.calibration;
  identity_accel_ = c.accel_matrix == identity3;
  identity_mag_ = c.mag_matrix == identity3;
  const lowpass_settings& l = settings_.lowpass;
  filtering_ = l.gyro_hz > 0.0 || l.accel_hz > 0.0 || l.mag_hz > 0.0;
}

vec3 preprocessor::calibrate(const vec3& raw, const vec3& offset, const matrix3& m) {
  const vec3 d = raw - offset;
  return {m[0] * d[0] + m[1] * d[1] + m[2] * d[2], m[3] * d[0] + m[4] * d[1] + m[5] * d[2],
          m[6] * d[0] + m[7] * d[1] + m[8] * d[2]};
}

void preprocessor::configure(double ts) {
  const lowpass_settings& l = settings_.lowpass;
  gyro_lp_.configure(butterworth_coefficients(l.gyro_hz, ts));
  accel_lp_.configure(butterworth_coefficients(l.accel_hz, ts));
  mag_lp_.configure(butterworth_coefficients(l.mag_hz, ts));
}

void preprocessor::process(vec3& gyro, vec3& accel, vec3& mag, bool has_mag, double temperature, double dt) {
  const calibration_settings& c = settings_.calibration;
  vec3 offset = c.gyro_offset;
  if (std::isfinite(temperature))
    offset = offset + (temperature - c.gyro_temperature_ref) * c.gyro_temperature_coeff;
  gyro = gyro - offset;
  accel = identity_accel_ ? accel - c.accel_offset : calibrate(accel, c.accel_offset, c.accel_matrix);
  if (has_mag) mag = identity_mag_ ? mag - c.mag_offset : calibrate(mag, c.mag_offset, c.mag_matrix);
  if (!filtering_) return;
  if (period_.update(dt)) configure(period_.period());
  // Until a sample period is known the filters pass samples through (they start from the first
  // filtered sample in steady state).
  if (period_.period() <= 0.0) return;
  gyro = gyro_lp_.step(gyro);
  accel = accel_lp_.step(accel);
  if (has_mag) mag = mag_lp_.step(mag);
}

void preprocessor::reset() {
  period_.reset();
  gyro_lp_.reset();
  accel_lp_.reset();
  mag_lp_.reset();
}

}  // namespace marionette::fusion
