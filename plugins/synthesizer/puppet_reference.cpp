#include "puppet_reference.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::synthesizer {

std::optional<reset_mode> parse_reset_mode(std::string_view name) {
  if (name == "heading") return reset_mode::heading;
  if (name == "full") return reset_mode::full;
  return std::nullopt;
}

quat puppet_reference::effective(double t) {
  if (!blend_start_) return *reference_;
  const double s = blend_ > 0.0 ? std::clamp((t - *blend_start_) / blend_, 0.0, 1.0) : 1.0;
  if (s >= 1.0) {
    blend_start_.reset();
    return *reference_;
  }
  return from_.slerp(s, same_hemisphere(*reference_, from_)).normalized();
}

quat puppet_reference::relative(const quat& q, double t) {
  last_q_ = q.normalized();
  last_t_ = t;
  if (!reference_) reference_ = last_q_;
  return last_q_ * effective(t).conjugate();
}

bool puppet_reference::reset(reset_mode mode) {
  if (!reference_) return false;
  const quat now = effective(last_t_);
  quat target = last_q_;
  if (mode == reset_mode::heading) {
    // The turn about the earth's vertical (ENU z) of the hand's rotation since the reference: its
    // twist. Taking the twist into the reference leaves the swing (the tilt) as it was.
    const quat r = last_q_ * now.conjugate();
    const double norm = std::hypot(r.w(), r.z());
    const quat twist = norm > 1e-9 ? quat(r.w() / norm, 0.0, 0.0, r.z() / norm) : quat::Identity();
    target = (twist * now).normalized();
  }
  from_ = now;
  reference_ = target;
  blend_start_ = last_t_;
  return true;
}

}  // namespace marionette::synthesizer
