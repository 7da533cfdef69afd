// The avatar skeleton every pose frame uses: 19 bones with VRM 1.0 humanoid names, rest pose a
// T-pose with identity local rotations (VRM "normalized" bones), avatar frame right-handed, +Y up,
// metres, facing +Z (so the avatar's left is +X). Immutable; thread-safe.
//
// The paper drives 18 joints; VRM's required torso, arm and leg bones give 17, and the two toes
// are added (19) because foot contact is judged on the toes. Shoulders are left out: the clips'
// clavicle motion is small and folds into the upper arms when retargeting.
#pragma once

#include "rotation.hpp"

#include <marionette/plugin.h>

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::synthesizer {

enum bone : int {
  hips,
  spine,
  chest,
  neck,
  head,
  left_upper_arm,
  left_lower_arm,
  left_hand,
  right_upper_arm,
  right_lower_arm,
  right_hand,
  left_upper_leg,
  left_lower_leg,
  left_foot,
  left_toes,
  right_upper_leg,
  right_lower_leg,
  right_foot,
  right_toes,
  bone_count
};

struct bone_info {
  const char* name;   // VRM humanoid bone name
  int parent;         // -1 for hips
  vec3 rest;          // offset from the parent in the T-pose, metres
  int primary_child;  // the child that gives the bone's direction, -1 for leaves
};

const std::array<bone_info, bone_count>& avatar_bones();
// The skeleton as the ABI describes it (static storage; valid for the life of the process).
const mar_skeleton& avatar_mar_skeleton();

std::optional<int> bone_by_name(std::string_view name);
// T-pose world positions of every bone.
std::array<vec3, bone_count> rest_positions();

// Joint groups of the paper (5.1) by name: rightLeg, leftLeg, rightArm, leftArm, torsoHead.
const std::vector<std::pair<std::string, std::vector<int>>>& joint_groups();
// Resolves a list of group or bone names to bones (in skeleton order, no duplicates);
// std::nullopt names the first unknown entry in *unknown.
std::optional<std::vector<int>> resolve_joints(const std::vector<std::string>& names, std::string* unknown);
// The bone on the other side (leftFoot <-> rightFoot); centre bones map to themselves.
int mirror_bone(int b);

}  // namespace marionette::synthesizer
