#include "broad_metric.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::fusion {

orientation_error broad_error(const quat& estimate, const quat& truth) {
  const quat d = normalized(estimate * conjugate(truth));
  const double w = std::abs(d.w), z = std::abs(d.z);
  orientation_error e;
  e.total = 2.0 * std::acos(std::min(w, 1.0));
  e.heading = 2.0 * std::atan2(z, w);
  e.inclination = 2.0 * std::acos(std::min(std::sqrt(w * w + z * z), 1.0));
  return e;
}

namespace {
double rms_deg(double sum, std::size_t n) {
  return n == 0 ? std::nan("") : std::sqrt(sum / static_cast<double>(n)) * rad_to_deg;
}
}  // namespace

double rmse_accumulator::total_deg() const { return rms_deg(total_, count_); }
double rmse_accumulator::heading_deg() const { return rms_deg(heading_, count_); }
double rmse_accumulator::inclination_deg() const { return rms_deg(inclination_, count_); }

}  // namespace marionette::fusion
