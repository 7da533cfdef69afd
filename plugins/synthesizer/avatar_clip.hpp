// A motion on the avatar skeleton (paper eq 20: m(t) = {p(t), q_1(t) .. q_n(t)}): root position
// and local rotations per frame, relative to the identity T-pose. Plain value; thread-safe to read.
#pragma once

#include "avatar_skeleton.hpp"
#include "bvh.hpp"

#include <array>
#include <string>
#include <vector>

namespace marionette::synthesizer {

struct avatar_frame {
  vec3 root = vec3::Zero();               // hips position, metres, avatar frame
  std::array<quat, bone_count> rotation;  // local rotations, w x y z
};

struct avatar_clip {
  std::string name;
  double frame_time = 1.0 / 30.0;
  std::vector<avatar_frame> frames;

  double duration() const { return frames.empty() ? 0.0 : frame_time * double(frames.size() - 1); }
};

// World positions of the bones of one frame (forward kinematics on the avatar's rest offsets).
std::array<vec3, bone_count> avatar_positions(const avatar_frame& frame);

// Makes quaternion signs continuous along the clip (each bone's q(t) on the side of q(t-1)).
void make_sign_continuous(avatar_clip& clip);

// The clip as a BVH motion on the avatar skeleton (hips: 6 channels, others: 3, Z X Y order,
// metres), which parse_bvh and three.js's BVHLoader read back; retargeting it is the identity.
bvh_motion to_bvh(const avatar_clip& clip);

}  // namespace marionette::synthesizer

namespace marionette::synthesizer {
// The clip's pose at `time` seconds (clamped to the clip), slerp between neighbouring frames.
avatar_frame sample_clip(const avatar_clip& clip, double time);
}  // namespace marionette::synthesizer
