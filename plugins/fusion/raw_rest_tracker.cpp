#include "raw_rest_tracker.hpp"

#include <cmath>

namespace marionette::fusion {

robust_settings raw_rest_settings() {
  robust_settings s;
  s.bias_clip = 10.0 * deg_to_rad;
  return s;
}

raw_rest_tracker::raw_rest_tracker(const robust_settings& settings) : settings_(settings) { reset(); }

double raw_rest_tracker::update(const mar_imu_sample& s) {
  bool finite = std::isfinite(s.t);
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(s.gyro[i]) && std::isfinite(s.accel[i]);
  if (!finite) {
    // A broken sample must not enter the filters (NaN compares as still).
    reset();
    return 0.0;
  }
  const bool discontinuous = (s.flags & MAR_IMU_DISCONTINUITY) != 0;
  double dt = have_t_ ? s.t - last_t_ : 0.0;
  if (discontinuous || !(dt >= 0.0) || dt > max_gap) {
    reset();
    dt = 0.0;
  }
  last_t_ = s.t;
  have_t_ = true;
  if (period_.update(dt)) detector_.set_period(period_.period());
  detector_.update_gyro({s.gyro[0], s.gyro[1], s.gyro[2]});
  detector_.update_accel({s.accel[0], s.accel[1], s.accel[2]}, dt);
  return dt;
}

void raw_rest_tracker::reset() {
  detector_.reset();
  period_.reset();
  // Until two sample times give the rate, the fusion's nominal 100 Hz.
  detector_.set_period(0.01);
  have_t_ = false;
}

}  // namespace marionette::fusion
