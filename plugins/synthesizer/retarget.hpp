// Retargeting: a BVH clip onto the avatar skeleton, once per clip (paper 5.1: "resampled and
// simplified to the skeleton structure of a 3D virtual avatar").
//
// A bone-name map picks the source joint of every avatar bone (profiles for the Bandai Namco,
// CMU MotionBuilder-style and CMU 3dsMax-style skeletons, and the avatar's own names). Each bone
// gets a per-clip rest correction so that the source's T-pose maps to the avatar's identity rest:
// q' = parentRestWorld * q * restWorld^-1, computed on world orientations so that source joints
// with no avatar bone (CMU's hip and collar joints) fold into their children. The source T-pose
// is not in the files (their zero-rotation poses differ, trap 2 of the data README); it is taken
// from the first frame: each bone is turned by the smallest rotation from its first-frame direction
// to its T-pose direction (twist kept from the first frame), after removing the body's heading.
// The clip is then turned to face +Z and recentred on the first frame's hips (x, z).
// Free functions; thread-safe.
#pragma once

#include "avatar_clip.hpp"
#include "bvh.hpp"

#include <array>
#include <string>

namespace marionette::synthesizer {

struct retarget_result {
  avatar_clip clip;
  std::string profile;                       // the name map used ("bandai", "cmu", "cmu-3dsmax", "avatar")
  std::array<int, bone_count> source_joint;  // BVH joint index of each avatar bone
  double scale = 1.0;                        // source units to metres (from the leg length)
};

// Throws std::invalid_argument naming the missing joints when no profile maps every bone.
retarget_result retarget(const bvh_motion& motion, const std::string& name = "");

}  // namespace marionette::synthesizer
