// Joint limits and degrees of freedom for post-processing (paper 5.3: "a predefined orientation
// limit and DOF for each joint"). Limits are boxes on each bone's rotation-vector components, in
// degrees: the range seen in the motion database widened by a margin, intersected with anatomical
// boxes, and never narrower than the clip being edited (a recorded pose is always allowed).
// Values; thread-safe to read.
#pragma once

#include "avatar_clip.hpp"

#include <array>
#include <vector>

namespace marionette::synthesizer {

struct joint_limit_settings {
  double margin_deg = 5.0;  // added on both sides of the database range; the soft knee lives here
};

struct joint_limits {
  std::array<std::array<double, 3>, bone_count> low;  // degrees, rotation-vector components
  std::array<std::array<double, 3>, bone_count> high;
  std::array<std::array<double, 3>, bone_count> seen_low;  // database range before the margin
  std::array<std::array<double, 3>, bone_count> seen_high;
};

// Anatomical boxes (degrees) of a bone's rotation vector, relative to the T-pose.
void anatomical_limits(int bone, std::array<double, 3>& low, std::array<double, 3>& high);
// Which rotation-vector components a bone may change (false = locked to the source's value):
// knees and toes are hinges about x, elbows turn about x (twist) and y (flexion).
std::array<bool, 3> bone_dof(int bone);

// Limits from the clips of the database (at least one).
joint_limits limits_from_clips(const std::vector<const avatar_clip*>& clips,
                               const joint_limit_settings& s = {});
// Widens limits so that every sample of clip lies inside the database range.
void include_clip(joint_limits& limits, const avatar_clip& clip);

// Soft clamp: identity inside the database range, then a smooth knee reaching the limit.
double soft_limit(double value, double seen_low, double seen_high, double low, double high);

}  // namespace marionette::synthesizer
