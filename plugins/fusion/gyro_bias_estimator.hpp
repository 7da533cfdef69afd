// Explicit gyro bias estimation with a 3-state Kalman filter: at rest the low-passed gyro measures
// the bias directly; in motion the inclination correction does, through the orientation (the
// vertical axis is unobservable from the accelerometer and is only weakly weighted). The state can
// be saved and restored. Not thread-safe: owned by one filter.
#pragma once

#include <array>

#include "lowpass.hpp"
#include "robust_settings.hpp"

namespace marionette::fusion {

using mat3 = std::array<double, 9>;  // row-major

class gyro_bias_estimator {
 public:
  explicit gyro_bias_estimator(const robust_settings& settings);

  void set_period(double ts);
  // One step after the inclination correction. q6: the corrected sensor -> earth orientation
  // without heading; accel_earth: the unit low-passed acceleration in that frame before the
  // correction; rest: the rest detector's state, gyro_lp its low-passed gyro.
  void update(const quat& q6, const vec3& accel_earth, bool rest, const vec3& gyro_lp);

  const vec3& bias() const { return bias_; }
  // The standard deviation (rad/s) of the worst axis of the estimate.
  double sigma() const;
  // Restores a saved estimate with its standard deviation (rad/s).
  void restore(const vec3& bias, double sigma);
  void reset();

 private:
  // Kalman measurement update for y = H b + noise, e = y - H b, noise variances w.
  void correct(const mat3& h, vec3 e, const vec3& w);
  // The same for a direct measurement of the bias (H = I) with equal noise on every axis.
  void correct_direct(vec3 e, double w);

  const robust_settings* settings_;
  double ts_ = 0.0;
  vec3 bias_{};
  mat3 p_{};  // covariance, (deg/s)^2
  double p0_ = 0.0, v_ = 0.0, w_motion_ = 0.0, w_vertical_ = 0.0, w_rest_ = 0.0;
  lowpass_filter<9> r_lp_;   // low-passed rotation matrix, matched to the acceleration low-pass
  lowpass_filter<2> rb_lp_;  // low-passed horizontal part of R b
};

}  // namespace marionette::fusion
