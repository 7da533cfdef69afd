#include "rest_detector.hpp"

#include <algorithm>

namespace marionette::fusion {

void rest_detector::set_period(double ts) {
  const auto c = butterworth_coefficients(cutoff_from_time_constant(settings_->rest_filter_tau), ts);
  const auto warmup = static_cast<std::size_t>(std::max(1.0, settings_->rest_filter_tau / ts));
  gyro_lp_.configure(c, warmup);
  accel_lp_.configure(c, warmup);
}

void rest_detector::update_gyro(const vec3& gyro) {
  gyro_lp_value_ = gyro_lp_.step(gyro);
  const vec3 d = gyro - gyro_lp_value_;
  const double th = settings_->rest_gyro_threshold;
  const double clip = settings_->bias_clip;
  if (dot(d, d) >= th * th || std::abs(gyro_lp_value_[0]) > clip || std::abs(gyro_lp_value_[1]) > clip ||
      std::abs(gyro_lp_value_[2]) > clip)
    still_broken();
}

void rest_detector::update_accel(const vec3& accel, double dt) {
  const vec3 lp = accel_lp_.step(accel);
  const vec3 d = accel - lp;
  const double th = settings_->rest_accel_threshold;
  if (dot(d, d) >= th * th) {
    still_broken();
    return;
  }
  rest_time_ += dt;
  if (rest_time_ >= settings_->rest_min_time) at_rest_ = true;
}

void rest_detector::reset() {
  gyro_lp_.reset();
  accel_lp_.reset();
  gyro_lp_value_ = {};
  still_broken();
}

}  // namespace marionette::fusion
