#include "sensor/sample_checker.hpp"

#include <cmath>

namespace marionette::sensor {

const char* to_string(drop_reason reason) noexcept {
  switch (reason) {
    case drop_reason::malformed:
      return "malformed";
    case drop_reason::overlong_line:
      return "overlong_line";
    case drop_reason::not_finite:
      return "not_finite";
    case drop_reason::out_of_range:
      return "out_of_range";
    case drop_reason::time_backwards:
      return "time_backwards";
    case drop_reason::bad_crc:
      return "bad_crc";
    case drop_reason::unknown_type:
      return "unknown_type";
  }
  return "unknown";
}

sample_checker::sample_checker(const range_limits& limits)
    : gyro_max_(limits.gyro_dps * deg_to_rad),
      accel_max_(limits.accel_g * standard_gravity),
      mag_max_(limits.mag_ut) {}

void sample_checker::reset() {
  has_previous_ = false;
  last_t_ = 0.0;
  last_seq_ = 0;
  last_buttons_ = 0;
  run_ = 0;
}

void sample_checker::check(raw_sample& raw, double host_t, sample_receiver& out) {
  mar_imu_sample& s = raw.imu;
  s.host_t = host_t;
  s.flags &= ~(MAR_IMU_HAS_MAG | MAR_IMU_HAS_TEMPERATURE | MAR_IMU_HOST_TIME);
  if (!raw.has_time) {
    s.t = host_t;
    s.flags |= MAR_IMU_HOST_TIME;
  }
  // A magnetometer or thermometer reading is present only when all of it is a number; NaN on
  // the wire is how a sensor says "not measured". Infinity is an error, not an absence.
  const bool mag_nan = std::isnan(s.mag[0]) || std::isnan(s.mag[1]) || std::isnan(s.mag[2]);
  if (mag_nan) {
    s.mag[0] = s.mag[1] = s.mag[2] = NAN;
  } else {
    s.flags |= MAR_IMU_HAS_MAG;
  }
  if (!std::isnan(s.temperature)) s.flags |= MAR_IMU_HAS_TEMPERATURE;

  if (!is_finite(raw)) return out.on_drop(drop_reason::not_finite);
  if (!is_in_range(s)) return out.on_drop(drop_reason::out_of_range);
  if (is_in_order(s.t)) {
    run_ = 0;
  } else if (completes_resync(s.t)) {
    out.on_resync();
  } else {
    return out.on_drop(drop_reason::time_backwards);
  }
  track_sequence(raw, out);
  apply_button_edges(s);
  has_previous_ = true;
  last_t_ = s.t;
  out.on_sample(s);
}

// Gyro, accel and time must be finite; mag and temperature may be absent (NaN) but not infinite.
bool sample_checker::is_finite(const raw_sample& raw) const {
  const mar_imu_sample& s = raw.imu;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.gyro[i]) || !std::isfinite(s.accel[i])) return false;
    if ((s.flags & MAR_IMU_HAS_MAG) && !std::isfinite(s.mag[i])) return false;
  }
  if ((s.flags & MAR_IMU_HAS_TEMPERATURE) && !std::isfinite(s.temperature)) return false;
  return std::isfinite(s.t);
}

bool sample_checker::is_in_range(const mar_imu_sample& s) const {
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(s.gyro[i]) > gyro_max_ || std::fabs(s.accel[i]) > accel_max_) return false;
    if ((s.flags & MAR_IMU_HAS_MAG) && std::fabs(s.mag[i]) > mag_max_) return false;
  }
  return true;
}

// Equal times pass (a sensor with a coarse clock may stamp two samples alike); earlier ones don't.
bool sample_checker::is_in_order(double t) const { return !has_previous_ || t >= last_t_; }

bool sample_checker::completes_resync(double t) {
  const bool continues = run_ > 0 && t >= run_t_ && t - run_t_ <= resync_step;
  run_ = continues ? run_ + 1 : 1;
  run_t_ = t;
  if (run_ < resync_run) return false;
  run_ = 0;
  return true;
}

// The sensor's own sequence number is kept and its gaps counted; without one, the source counts.
void sample_checker::track_sequence(raw_sample& raw, sample_receiver& out) {
  if (raw.has_seq) {
    if (has_previous_ && raw.imu.seq > last_seq_ + 1) out.on_sequence_gap(raw.imu.seq - last_seq_ - 1);
    last_seq_ = raw.imu.seq;
  } else {
    raw.imu.seq = running_seq_;
    last_seq_ = running_seq_;
  }
  ++running_seq_;
}

// Edges against the previous accepted sample of this source (a new source starts all released).
void sample_checker::apply_button_edges(mar_imu_sample& s) {
  s.pressed = s.buttons & ~last_buttons_;
  s.released = last_buttons_ & ~s.buttons;
  last_buttons_ = s.buttons;
}

}  // namespace marionette::sensor
