#include "sinks/vmc_frame.hpp"

#include "sinks/osc.hpp"

#include <algorithm>
#include <cctype>

namespace marionette::sinks::vmc {

std::string unity_bone_name(std::string_view vrm_name) {
  std::string name(vrm_name);
  if (!name.empty()) name[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
  return name;
}

std::array<float, 3> to_unity_position(const double p[3]) {
  return {static_cast<float>(-p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
}

std::array<float, 4> to_unity_rotation(const double q[4]) {
  return {static_cast<float>(q[1]), static_cast<float>(-q[2]), static_cast<float>(-q[3]),
          static_cast<float>(q[0])};
}

namespace {

void put_transform(osc::message_writer& m, const std::array<float, 3>& p, const std::array<float, 4>& q) {
  m.add(p[0]).add(p[1]).add(p[2]).add(q[0]).add(q[1]).add(q[2]).add(q[3]);
}

}  // namespace

void encode_frame(const mar_pose_frame& frame, float time, std::string& out) {
  osc::bundle_writer bundle(out);
  bundle.message("/VMC/Ext/OK", "i").add(int32_t{1});
  bundle.message("/VMC/Ext/T", "f").add(time);

  const mar_skeleton* skeleton = frame.skeleton;
  const uint32_t bones = skeleton ? std::min(frame.bone_count, skeleton->bone_count) : 0;
  double root[3] = {frame.root[0], frame.root[1], frame.root[2]};
  if (bones > 0 && skeleton->bones[0].parent < 0)
    for (int k = 0; k < 3; ++k) root[k] -= skeleton->bones[0].rest[k];
  const double identity[4] = {1.0, 0.0, 0.0, 0.0};
  put_transform(bundle.message("/VMC/Ext/Root/Pos", "sfffffff").add(std::string_view("root")),
                to_unity_position(root), to_unity_rotation(identity));

  std::string name;
  for (uint32_t i = 0; i < bones; ++i) {
    const mar_bone& bone = skeleton->bones[i];
    if (bone.name == nullptr || bone.name[0] == '\0') continue;
    name = unity_bone_name(bone.name);
    put_transform(bundle.message("/VMC/Ext/Bone/Pos", "sfffffff").add(std::string_view(name)),
                  to_unity_position(bone.rest), to_unity_rotation(frame.rotations[i]));
  }
  bundle.finish();
}

}  // namespace marionette::sinks::vmc
