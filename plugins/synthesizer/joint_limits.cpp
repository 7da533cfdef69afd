#include "joint_limits.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace marionette::synthesizer {

void anatomical_limits(int b, std::array<double, 3>& lo, std::array<double, 3>& hi) {
  lo = {-180, -180, -180};
  hi = {180, 180, 180};
  switch (b) {
    case left_lower_leg:
    case right_lower_leg:
      lo = {-15, -45, -45}, hi = {170, 45, 45};
      break;
    case left_lower_arm:
      lo = {-120, -170, -45}, hi = {120, 20, 45};
      break;
    case right_lower_arm:
      lo = {-120, -20, -45}, hi = {120, 170, 45};
      break;
    case neck:
    case head:
      lo = {-90, -90, -90}, hi = {90, 90, 90};
      break;
    case left_toes:
    case right_toes:
      lo = {-60, -30, -30}, hi = {60, 30, 30};
      break;
    default:
      break;
  }
}

std::array<bool, 3> bone_dof(int b) {
  switch (b) {
    case left_lower_leg:
    case right_lower_leg:
    case left_toes:
    case right_toes:
      return {true, false, false};
    case left_lower_arm:
    case right_lower_arm:
      return {true, true, false};
    default:
      return {true, true, true};
  }
}

namespace {
void widen_seen(joint_limits& l, const avatar_clip& clip) {
  for (const avatar_frame& f : clip.frames)
    for (int b = 0; b < bone_count; ++b) {
      const vec3 r = rotation_vector(f.rotation[b]) * deg_per_rad;
      for (int k = 0; k < 3; ++k) {
        l.seen_low[b][k] = std::min(l.seen_low[b][k], r[k]);
        l.seen_high[b][k] = std::max(l.seen_high[b][k], r[k]);
      }
    }
}
}  // namespace

joint_limits limits_from_clips(const std::vector<const avatar_clip*>& clips, const joint_limit_settings& s) {
  joint_limits l;
  const double inf = std::numeric_limits<double>::infinity();
  for (int b = 0; b < bone_count; ++b) l.seen_low[b] = {inf, inf, inf}, l.seen_high[b] = {-inf, -inf, -inf};
  for (const avatar_clip* c : clips) widen_seen(l, *c);
  for (int b = 0; b < bone_count; ++b) {
    std::array<double, 3> alo, ahi;
    anatomical_limits(b, alo, ahi);
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(l.seen_low[b][k])) l.seen_low[b][k] = l.seen_high[b][k] = 0.0;
      // database range inside the anatomical box, but never narrower than what was recorded
      const double seen_lo = l.seen_low[b][k], seen_hi = l.seen_high[b][k];
      l.low[b][k] = std::min(std::max(seen_lo - s.margin_deg, alo[k]), seen_lo);
      l.high[b][k] = std::max(std::min(seen_hi + s.margin_deg, ahi[k]), seen_hi);
    }
  }
  return l;
}

void include_clip(joint_limits& l, const avatar_clip& clip) {
  joint_limits widened = l;
  widen_seen(widened, clip);
  for (int b = 0; b < bone_count; ++b)
    for (int k = 0; k < 3; ++k) {
      const double margin_lo = l.seen_low[b][k] - l.low[b][k];
      const double margin_hi = l.high[b][k] - l.seen_high[b][k];
      l.seen_low[b][k] = widened.seen_low[b][k];
      l.seen_high[b][k] = widened.seen_high[b][k];
      l.low[b][k] = std::min(l.low[b][k], l.seen_low[b][k] - margin_lo);
      l.high[b][k] = std::max(l.high[b][k], l.seen_high[b][k] + margin_hi);
    }
}

double soft_limit(double v, double seen_lo, double seen_hi, double lo, double hi) {
  if (v > seen_hi) {
    const double m = hi - seen_hi;
    return m > 0.0 ? seen_hi + m * std::tanh((v - seen_hi) / m) : seen_hi;
  }
  if (v < seen_lo) {
    const double m = seen_lo - lo;
    return m > 0.0 ? seen_lo - m * std::tanh((seen_lo - v) / m) : seen_lo;
  }
  return v;
}

}  // namespace marionette::synthesizer
