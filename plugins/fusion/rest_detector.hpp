// Rest detection from the gyro and the accelerometer: the sensor is at rest when both stay within
// a threshold of their own low-passed values for a minimum time and the low-passed rate is small
// enough to be a bias. Also keeps the low-passed gyro, the bias measurement at rest.
// Not thread-safe: owned by one filter.
#pragma once

#include "lowpass.hpp"
#include "robust_settings.hpp"

namespace marionette::fusion {

class rest_detector {
 public:
  explicit rest_detector(const robust_settings& settings) : settings_(&settings) {}

  // Recomputes the filter coefficients for sample period ts (s).
  void set_period(double ts);
  void update_gyro(const vec3& gyro);
  // dt (s): time since the previous sample, accumulated as rest time.
  void update_accel(const vec3& accel, double dt);

  bool at_rest() const { return at_rest_; }
  double rest_time() const { return rest_time_; }
  const vec3& gyro_lowpassed() const { return gyro_lp_value_; }
  void reset();

 private:
  void still_broken() {
    rest_time_ = 0.0;
    at_rest_ = false;
  }

  const robust_settings* settings_;
  lowpass_filter<3> gyro_lp_, accel_lp_;
  vec3 gyro_lp_value_{};
  double rest_time_ = 0.0;
  bool at_rest_ = false;
};

}  // namespace marionette::fusion
