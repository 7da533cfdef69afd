// Magnetic disturbance detection and rejection: compares the field's norm and dip angle (both
// low-passed) with a learned reference; while they disagree, the heading correction is switched
// off for at most a bounded time, then only weakened. A field that stays consistent while the
// sensor moves for long enough becomes the new reference (re-learning after a lasting change).
// Not thread-safe: owned by one filter.
#pragma once

#include "lowpass.hpp"
#include "robust_settings.hpp"

namespace marionette::fusion {

class mag_disturbance {
 public:
  explicit mag_disturbance(const robust_settings& settings) : settings_(&settings) {}

  void set_period(double ts);
  // One magnetometer sample in the heading-free earth frame; gyro_lp: low-passed rate (rad/s);
  // dt: time since the previous sample (s).
  void update(const vec3& mag_earth, const vec3& gyro_lp, double dt);
  // The gain to apply to the heading correction, given the undisturbed gain k.
  double gain(double k, double dt);

  bool disturbed() const { return disturbed_; }
  double reference_norm() const { return ref_norm_; }
  double reference_dip() const { return ref_dip_; }
  void reset();

 private:
  bool agrees(double norm, double dip, double ref_norm, double ref_dip) const {
    return std::abs(norm - ref_norm) < settings_->mag_norm_threshold * ref_norm &&
           std::abs(dip - ref_dip) < settings_->mag_dip_threshold;
  }

  const robust_settings* settings_;
  lowpass_filter<2> norm_dip_lp_;
  double k_ref_ = 0.0;
  double ref_norm_ = 0.0, ref_dip_ = 0.0;              // learned reference (0 = none yet)
  double candidate_norm_ = 0.0, candidate_dip_ = 0.0;  // a possible new reference
  double candidate_time_ = 0.0, undisturbed_time_ = 0.0, reject_time_ = 0.0;
  bool disturbed_ = true;  // no reference yet
};

}  // namespace marionette::fusion
