#include "mag_disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::fusion {

void mag_disturbance::set_period(double ts) {
  const robust_settings& s = *settings_;
  norm_dip_lp_.configure(butterworth_coefficients(cutoff_from_time_constant(s.mag_current_tau), ts),
                         static_cast<std::size_t>(std::max(1.0, s.mag_current_tau / ts)));
  k_ref_ = s.mag_ref_tau > 0.0 ? 1.0 - std::exp(-ts / s.mag_ref_tau) : 1.0;
}

void mag_disturbance::update(const vec3& mag_earth, const vec3& gyro_lp, double dt) {
  const robust_settings& s = *settings_;
  const double n = norm(mag_earth);
  if (!(n > 0.0)) return;
  // Dip: the angle of the field below the horizontal.
  const auto nd = norm_dip_lp_.step({n, -std::asin(std::clamp(mag_earth[2] / n, -1.0, 1.0))});
  const double cur_norm = nd[0], cur_dip = nd[1];

  if (agrees(cur_norm, cur_dip, ref_norm_, ref_dip_)) {
    undisturbed_time_ += dt;
    if (undisturbed_time_ >= s.mag_min_undisturbed_time) {
      disturbed_ = false;
      ref_norm_ += k_ref_ * (cur_norm - ref_norm_);
      ref_dip_ += k_ref_ * (cur_dip - ref_dip_);
    }
  } else {
    undisturbed_time_ = 0.0;
    disturbed_ = true;
  }

  // Re-learning: a field that stays consistent while the sensor turns is a new environment.
  if (agrees(cur_norm, cur_dip, candidate_norm_, candidate_dip_)) {
    if (norm(gyro_lp) >= s.mag_new_min_gyro) candidate_time_ += dt;
    candidate_norm_ += k_ref_ * (cur_norm - candidate_norm_);
    candidate_dip_ += k_ref_ * (cur_dip - candidate_dip_);
    const bool first = ref_norm_ == 0.0;
    if (disturbed_ &&
        (candidate_time_ >= s.mag_new_time || (first && candidate_time_ >= s.mag_new_first_time))) {
      ref_norm_ = candidate_norm_;
      ref_dip_ = candidate_dip_;
      disturbed_ = false;
      undisturbed_time_ = s.mag_min_undisturbed_time;
    }
  } else {
    candidate_time_ = 0.0;
    candidate_norm_ = cur_norm;
    candidate_dip_ = cur_dip;
  }
}

double mag_disturbance::gain(double k, double dt) {
  const robust_settings& s = *settings_;
  if (disturbed_) {
    if (reject_time_ <= s.mag_max_rejection_time) {
      reject_time_ += dt;
      return 0.0;
    }
    return k / s.mag_rejection_factor;
  }
  reject_time_ = std::max(reject_time_ - s.mag_rejection_factor * dt, 0.0);
  return k;
}

void mag_disturbance::reset() {
  norm_dip_lp_.reset();
  ref_norm_ = ref_dip_ = candidate_norm_ = candidate_dip_ = 0.0;
  candidate_time_ = undisturbed_time_ = reject_time_ = 0.0;
  disturbed_ = true;
}

}  // namespace marionette::fusion
