// BVH export of a pose recording, for Blender, Unity and other BVH importers: the recorded
// skeleton as the hierarchy (offsets = rest offsets, metres), the root with X/Y/Z position and
// Z/X/Y rotation channels, every other bone Z/X/Y rotations, frames resampled at a fixed rate
// (slerp between recorded frames). Written with the synthesizer's BVH writer, so the project's
// BVH loader reads it back. Pure functions; thread-safe.
#pragma once

#include "sinks/pose_recording.hpp"

#include <map>
#include <string>

namespace marionette::synthesizer {
struct bvh_motion;
}

namespace marionette::sinks {

struct bvh_export_settings {
  double fps = 60.0;  // output frame rate; 0 = one BVH frame per recorded frame
  // BVH joint name per recorded bone name (e.g. "hips" -> "Hips"); bones not listed keep theirs.
  std::map<std::string, std::string> bone_names;
};

// Throws std::invalid_argument for a recording without bones or frames.
synthesizer::bvh_motion to_bvh_motion(const pose_recording& recording,
                                      const bvh_export_settings& settings = {});
std::string to_bvh_text(const pose_recording& recording, const bvh_export_settings& settings = {});

}  // namespace marionette::sinks
