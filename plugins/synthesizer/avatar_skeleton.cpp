#include "avatar_skeleton.hpp"

#include <algorithm>

namespace marionette::synthesizer {

const std::array<bone_info, bone_count>& avatar_bones() {
  static const std::array<bone_info, bone_count> bones{{
      {"hips", -1, {0.0, 0.95, 0.0}, spine},
      {"spine", hips, {0.0, 0.10, 0.0}, chest},
      {"chest", spine, {0.0, 0.15, 0.0}, neck},
      {"neck", chest, {0.0, 0.22, 0.0}, head},
      {"head", neck, {0.0, 0.10, 0.0}, -1},
      {"leftUpperArm", chest, {0.17, 0.17, 0.0}, left_lower_arm},
      {"leftLowerArm", left_upper_arm, {0.28, 0.0, 0.0}, left_hand},
      {"leftHand", left_lower_arm, {0.25, 0.0, 0.0}, -1},
      {"rightUpperArm", chest, {-0.17, 0.17, 0.0}, right_lower_arm},
      {"rightLowerArm", right_upper_arm, {-0.28, 0.0, 0.0}, right_hand},
      {"rightHand", right_lower_arm, {-0.25, 0.0, 0.0}, -1},
      {"leftUpperLeg", hips, {0.09, -0.05, 0.0}, left_lower_leg},
      {"leftLowerLeg", left_upper_leg, {0.0, -0.42, 0.0}, left_foot},
      {"leftFoot", left_lower_leg, {0.0, -0.42, 0.0}, left_toes},
      {"leftToes", left_foot, {0.0, -0.06, 0.12}, -1},
      {"rightUpperLeg", hips, {-0.09, -0.05, 0.0}, right_lower_leg},
      {"rightLowerLeg", right_upper_leg, {0.0, -0.42, 0.0}, right_foot},
      {"rightFoot", right_lower_leg, {0.0, -0.42, 0.0}, right_toes},
      {"rightToes", right_foot, {0.0, -0.06, 0.12}, -1},
  }};
  return bones;
}

const mar_skeleton& avatar_mar_skeleton() {
  static const std::array<mar_bone, bone_count> bones = [] {
    std::array<mar_bone, bone_count> out{};
    for (int i = 0; i < bone_count; ++i) {
      const bone_info& b = avatar_bones()[i];
      out[i].name = b.name;
      out[i].parent = b.parent;
      for (int k = 0; k < 3; ++k) out[i].rest[k] = b.rest[k];
    }
    return out;
  }();
  static const mar_skeleton skeleton{bone_count, bones.data()};
  return skeleton;
}

std::optional<int> bone_by_name(std::string_view name) {
  for (int i = 0; i < bone_count; ++i)
    if (name == avatar_bones()[i].name) return i;
  return std::nullopt;
}

std::array<vec3, bone_count> rest_positions() {
  std::array<vec3, bone_count> p;
  for (int i = 0; i < bone_count; ++i) {
    const bone_info& b = avatar_bones()[i];
    p[i] = b.parent < 0 ? b.rest : vec3(p[b.parent] + b.rest);
  }
  return p;
}

const std::vector<std::pair<std::string, std::vector<int>>>& joint_groups() {
  static const std::vector<std::pair<std::string, std::vector<int>>> groups{
      {"rightLeg", {right_upper_leg, right_lower_leg, right_foot, right_toes}},
      {"leftLeg", {left_upper_leg, left_lower_leg, left_foot, left_toes}},
      {"rightArm", {right_upper_arm, right_lower_arm, right_hand}},
      {"leftArm", {left_upper_arm, left_lower_arm, left_hand}},
      {"torsoHead", {spine, chest, neck, head}},
  };
  return groups;
}

std::optional<std::vector<int>> resolve_joints(const std::vector<std::string>& names, std::string* unknown) {
  std::vector<bool> used(bone_count, false);
  for (const std::string& name : names) {
    bool found = false;
    for (const auto& [group, members] : joint_groups())
      if (group == name) {
        for (int b : members) used[b] = true;
        found = true;
      }
    if (!found) {
      if (const auto b = bone_by_name(name)) {
        used[*b] = true;
        found = true;
      }
    }
    if (!found) {
      if (unknown) *unknown = name;
      return std::nullopt;
    }
  }
  std::vector<int> out;
  for (int i = 0; i < bone_count; ++i)
    if (used[i]) out.push_back(i);
  return out;
}

int mirror_bone(int b) {
  if (b >= left_upper_arm && b <= left_hand) return b + 3;
  if (b >= right_upper_arm && b <= right_hand) return b - 3;
  if (b >= left_upper_leg && b <= left_toes) return b + 4;
  if (b >= right_upper_leg && b <= right_toes) return b - 4;
  return b;
}

}  // namespace marionette::synthesizer
