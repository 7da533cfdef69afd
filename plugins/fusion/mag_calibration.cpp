#include "mag_calibration.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::fusion {

mag_calibration::mag_calibration(const mag_calibration_settings& settings)
    : settings_(settings), separation_(settings.min_separation_ut) {
  kept_.reserve(settings_.max_samples);
}

bool mag_calibration::add(const mar_imu_sample& s) {
  if ((s.flags & MAR_IMU_HAS_MAG) == 0) return false;
  return add(vec3{s.mag[0], s.mag[1], s.mag[2]});
}

bool mag_calibration::far_from_kept(const vec3& v) const {
  const double limit = separation_ * separation_;
  for (const vec3& k : kept_) {
    const vec3 d = v - k;
    if (dot(d, d) < limit) return false;
  }
  return true;
}

// Greedy: keep each reading, in order, that is far enough from those kept before it.
void mag_calibration::thin() {
  std::vector<vec3> all;
  all.swap(kept_);
  kept_.reserve(settings_.max_samples);
  for (const vec3& v : all)
    if (far_from_kept(v)) kept_.push_back(v);
}

void mag_calibration::recount() {
  coverage_.clear();
  for (const vec3& v : kept_) coverage_.add(v - centre_);
}

bool mag_calibration::add(const vec3& raw) {
  if (state_ != calibration_state::collecting || settings_.max_samples == 0) return false;
  if (!std::isfinite(raw[0]) || !std::isfinite(raw[1]) || !std::isfinite(raw[2])) return false;
  ++seen_;
  if (!far_from_kept(raw)) return false;
  bool thinned = false;
  while (kept_.size() >= settings_.max_samples) {
    separation_ = separation_ > 0.0 ? 2.0 * separation_ : 1.0;
    thin();
    thinned = true;
  }
  const bool keep = far_from_kept(raw);
  if (keep) {
    if (kept_.empty()) lo_ = hi_ = raw;
    kept_.push_back(raw);
    for (int i = 0; i < 3; ++i) {
      lo_[i] = std::min(lo_[i], raw[i]);
      hi_[i] = std::max(hi_[i], raw[i]);
    }
  }
  // Recount when the kept set was thinned or the centre estimate has moved by more than 5 % of
  // the cloud's size; otherwise just count this direction.
  const vec3 centre = 0.5 * (lo_ + hi_);
  const double size = std::max({hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]});
  if (thinned || norm(centre - centre_) > 0.05 * size) {
    centre_ = centre;
    recount();
  } else if (keep) {
    coverage_.add(raw - centre_);
  }
  return keep;
}

double mag_calibration::progress() const {
  if (state_ == calibration_state::done) return 1.0;
  const double need = settings_.fit.min_coverage;
  return need > 0.0 ? std::min(1.0, coverage_.fraction() / need) : 1.0;
}

const ellipsoid_fit_result& mag_calibration::finish() {
  if (state_ != calibration_state::collecting) return result_;
  result_ = fit_ellipsoid(kept_, settings_.fit);
  state_ = result_.ok ? calibration_state::done : calibration_state::failed;
  return result_;
}

void mag_calibration::reset() {
  state_ = calibration_state::collecting;
  kept_.clear();
  lo_ = hi_ = centre_ = {};
  separation_ = settings_.min_separation_ut;
  seen_ = 0;
  coverage_.clear();
  result_ = {};
}

}  // namespace marionette::fusion
