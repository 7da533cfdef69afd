#include "retarget.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <vector>

namespace marionette::synthesizer {

namespace {

struct name_profile {
  const char* name;
  std::array<const char*, bone_count> joints;  // source joint name per avatar bone
};

const std::vector<name_profile>& profiles() {
  static const std::vector<name_profile> list{
      {"bandai",
       {"Hips", "Spine", "Chest", "Neck", "Head", "UpperArm_L", "LowerArm_L", "Hand_L", "UpperArm_R",
        "LowerArm_R", "Hand_R", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L", "UpperLeg_R", "LowerLeg_R",
        "Foot_R", "Toes_R"}},
      {"cmu",
       {"Hips", "Spine", "Spine1", "Neck1", "Head", "LeftArm", "LeftForeArm", "LeftHand", "RightArm",
        "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RightUpLeg",
        "RightLeg", "RightFoot", "RightToeBase"}},
      {"cmu-3dsmax",
       {"Hips", "Chest", "Chest2", "Neck", "Head", "LeftShoulder", "LeftElbow", "LeftWrist", "RightShoulder",
        "RightElbow", "RightWrist", "LeftHip", "LeftKnee", "LeftAnkle", "LeftToe", "RightHip", "RightKnee",
        "RightAnkle", "RightToe"}},
  };
  return list;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

int find_ci(const bvh_motion& m, std::string_view name) {
  const std::string want = lower(name);
  for (size_t i = 0; i < m.joints.size(); ++i)
    if (lower(m.joints[i].name) == want) return static_cast<int>(i);
  return -1;
}

// Picks the profile that maps every bone; the avatar's own names first.
std::pair<std::string, std::array<int, bone_count>> pick_profile(const bvh_motion& m) {
  std::array<int, bone_count> own{};
  bool all = true;
  for (int b = 0; b < bone_count; ++b) all &= (own[b] = m.find(avatar_bones()[b].name)) >= 0;
  if (all) return {"avatar", own};
  std::string best_missing;
  size_t best_count = bone_count + 1;
  for (const name_profile& p : profiles()) {
    std::array<int, bone_count> map{};
    std::vector<std::string> missing;
    for (int b = 0; b < bone_count; ++b)
      if ((map[b] = find_ci(m, p.joints[b])) < 0) missing.push_back(p.joints[b]);
    // the 3dsMax names reuse "LeftShoulder" for the upper arm: require its collar to be present
    if (std::string(p.name) == "cmu-3dsmax" && find_ci(m, "LeftCollar") < 0) missing.push_back("LeftCollar");
    if (missing.empty()) return {p.name, map};
    if (missing.size() < best_count) {
      best_count = missing.size();
      best_missing = fmt::format("{} (profile {})", fmt::join(missing, ", "), p.name);
    }
  }
  throw std::invalid_argument("no bone-name map fits this skeleton; missing joints: " + best_missing);
}

double chain_length(const bvh_motion& m, int from, int to) {
  double length = 0.0;
  for (int j = to; j != from && j >= 0; j = m.joints[j].parent) length += m.joints[j].offset.norm();
  return length;
}

}  // namespace

retarget_result retarget(const bvh_motion& m, const std::string& name) {
  if (m.frame_count < 1) throw std::invalid_argument("the clip has no frames");
  retarget_result out;
  auto [profile, map] = pick_profile(m);
  out.profile = profile;
  out.source_joint = map;
  out.clip.name = name;
  out.clip.frame_time = m.frame_time;
  out.clip.frames.resize(size_t(m.frame_count));
  const auto& bones = avatar_bones();

  if (profile == "avatar") {  // already on the avatar skeleton: rotations are relative to the T-pose
    for (int f = 0; f < m.frame_count; ++f) {
      avatar_frame& fr = out.clip.frames[f];
      for (int b = 0; b < bone_count; ++b) fr.rotation[b] = bvh_local_rotation(m, map[b], f);
      fr.root = bvh_forward_kinematics(m, f, {false, map[hips]}).position[map[hips]];
    }
    make_sign_continuous(out.clip);
    return out;
  }

  fk_settings fk;
  fk.motion_root = map[hips];  // Bandai's root translation lives on Hips, a child of joint_Root
  // Leg length (hip to ankle) gives the scale from source units to the avatar's metres.
  const double source_leg = chain_length(m, map[left_upper_leg], map[left_foot]);
  const double avatar_leg = bones[left_lower_leg].rest.norm() + bones[left_foot].rest.norm();
  if (source_leg <= 0.0) throw std::invalid_argument("the clip's legs have zero length");
  out.scale = avatar_leg / source_leg;

  const bvh_pose first = bvh_forward_kinematics(m, 0, fk);
  // Heading of the body on the first frame: the left-right axis from the hips and shoulders.
  const vec3 lateral = (first.position[map[left_upper_leg]] - first.position[map[right_upper_leg]]) +
                       (first.position[map[left_upper_arm]] - first.position[map[right_upper_arm]]);
  const double heading = std::atan2(-lateral.z(), lateral.x());
  const quat unheading = axis_rotation(1, -heading);

  // Rest world orientation T_b of every bone: T_b = R_fix * unheading * W_b(0).
  std::array<quat, bone_count> rest_world;
  std::array<quat, bone_count> fix;
  for (int b = 0; b < bone_count; ++b) {
    const int child = bones[b].primary_child;
    fix[b] = b == hips ? quat::Identity() : fix[bones[b].parent];  // leaves keep the parent's fix
    if (child >= 0) {
      const vec3 d0 = unheading * (first.position[map[child]] - first.position[map[b]]);
      const vec3 dt = bones[child].rest;
      if (d0.norm() > 1e-9) fix[b] = quat::FromTwoVectors(d0, dt);
    }
    rest_world[b] = fix[b] * unheading * first.rotation[map[b]];
  }
  const vec3 origin = first.position[map[hips]];
  for (int f = 0; f < m.frame_count; ++f) {
    const bvh_pose pose = f == 0 ? first : bvh_forward_kinematics(m, f, fk);
    avatar_frame& fr = out.clip.frames[f];
    std::array<quat, bone_count> world;
    for (int b = 0; b < bone_count; ++b) {
      world[b] = unheading * pose.rotation[map[b]] * rest_world[b].conjugate();
      const int parent = bones[b].parent;
      // q' = parentRestWorld * q * restWorld^-1, here with the source's world rotations
      fr.rotation[b] = parent < 0 ? world[b] : quat(world[parent].conjugate() * world[b]);
    }
    vec3 p = pose.position[map[hips]] - vec3(origin.x(), 0.0, origin.z());
    fr.root = unheading * p * out.scale;
  }
  make_sign_continuous(out.clip);
  return out;
}

}  // namespace marionette::synthesizer
