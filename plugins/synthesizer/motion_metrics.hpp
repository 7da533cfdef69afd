// Quality metrics of a synthesized motion (the synth-eval figures) and foot-contact detection.
// Free functions; thread-safe.
#pragma once

#include "avatar_clip.hpp"

#include <vector>

namespace marionette::synthesizer {

struct contact_settings {
  double height = 0.05;  // toes within this of the clip's lowest toe height, metres
  double speed = 0.6;    // and moving slower than this horizontally, m/s
};

// contact[side][frame], side 0 = left, 1 = right (judged on the toes).
std::array<std::vector<bool>, 2> detect_contacts(const avatar_clip& clip, const contact_settings& s = {});

// Mean horizontal toe displacement per frame during contact (both this frame and the previous
// in contact), metres; 0 when the clip has no such frame.
double foot_sliding(const avatar_clip& clip, const std::array<std::vector<bool>, 2>& contacts);

// RMS of the third time derivative of the end effectors' positions (head, hands, toes), m/s^3.
double end_effector_rms_jerk(const avatar_clip& clip);

// Largest change of any bone's length from its rest length over the clip, metres.
double bone_length_change(const avatar_clip& clip);

// Largest rotation between the two clips' local rotations (same frame count), degrees.
double max_rotation_difference_deg(const avatar_clip& a, const avatar_clip& b);

// The clip resampled to `frames` frames spanning the same time (slerp; time alignment by duration).
avatar_clip resample_clip(const avatar_clip& clip, int frames);

}  // namespace marionette::synthesizer
