// The robust mode of the complementary filter. The paper's structure (gyro integration corrected
// by gravity and the magnetic field, section 3.2) with the changes the BROAD benchmark asks for:
//  - the orientation is split in three: the gyro strapdown integration into an almost-inertial
//    frame I, an inclination correction I -> E' and a heading correction E' -> E (ENU);
//  - inclination comes from the acceleration low-passed in the frame I, so that translations
//    average out instead of tilting the estimate;
//  - the magnetometer only turns the heading, never the inclination;
//  - the gyro bias is estimated explicitly (gyro_bias_estimator), above all at rest;
//  - magnetic disturbances are detected and rejected (mag_disturbance);
//  - every gain is a time constant in seconds; coefficients follow the measured sample rate.
// Not thread-safe: one instance per stage.
#pragma once

#include "gyro_bias_estimator.hpp"
#include "lowpass.hpp"
#include "mag_disturbance.hpp"
#include "rest_detector.hpp"
#include "robust_settings.hpp"

namespace marionette::fusion {

class robust_filter {
 public:
  // The sample period assumed until two sample times have been seen.
  static constexpr double nominal_period = 0.01;
  // Gaps longer than this (s) are not integrated (lost samples, a paused sensor).
  static constexpr double max_gap = 1.0;

  explicit robust_filter(const robust_settings& settings = {});
  robust_filter(const robust_filter&) = delete;
  robust_filter& operator=(const robust_filter&) = delete;

  // One sample: gyro rad/s, accel m/s^2, mag any unit or nullptr when absent; dt: time since the
  // previous sample (s), <= 0 for the first one.
  void update(const vec3& gyro, const vec3& accel, const vec3* mag, double dt);

  // Sensor -> ENU. Without a magnetometer the heading is the gyro's, starting at 0.
  quat orientation() const { return about_z(delta_) * orientation_6d(); }
  // Sensor -> E' (heading-free earth frame).
  quat orientation_6d() const { return acc_quat_ * gyr_quat_; }
  const vec3& gyro_bias() const { return bias_.bias(); }
  double gyro_bias_sigma() const { return bias_.sigma(); }
  void restore_gyro_bias(const vec3& bias, double sigma) { bias_.restore(bias, sigma); }
  bool at_rest() const { return rest_.at_rest(); }
  bool mag_used() const { return mag_used_; }
  bool mag_disturbed() const { return settings_.mag_rejection && mag_dist_.disturbed(); }
  double sample_period() const { return period_.period(); }
  const robust_settings& settings() const { return settings_; }
  const mag_disturbance& mag_state() const { return mag_dist_; }
  void reset(bool keep_gyro_bias = true);

 private:
  void set_period(double ts);
  // Gyro prediction: q_I = q_I ⊗ exp((ω - b) Δt / 2), the paper's equations 1 to 3 integrated
  // exactly for a constant rate over the step.
  void update_gyro(const vec3& gyro, double dt);
  // Inclination: the low-passed acceleration in I, rotated by the current correction, is turned
  // onto the vertical by the smallest rotation; then the bias estimator sees the disagreement.
  void update_accel(const vec3& accel, double dt);
  // Heading: first-order filter of the angle between the measured horizontal field and north.
  void update_mag(const vec3& mag, double dt);

  robust_settings settings_;
  sample_period_tracker period_;
  double ts_ = 0.0;
  quat gyr_quat_{}, acc_quat_{};
  double delta_ = 0.0;  // heading correction, rad
  lowpass_filter<3> accel_lp_;
  rest_detector rest_;
  gyro_bias_estimator bias_;
  mag_disturbance mag_dist_;
  double k_mag_ = 0.0, k_mag_init_ = 1.0;
  bool started_ = false, mag_used_ = false;
};

}  // namespace marionette::fusion
