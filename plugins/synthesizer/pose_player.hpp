// The runtime side of the synthesizer: plays a synthesized clip at a modulated rate, blends into
// it from the current pose, returns smoothly to the idle pose (or idle loop) when it ends, and
// layers live puppetry rotations and the orientation offset on top. Not thread-safe: one owner
// (the stage, on the pipeline thread).
#pragma once

#include "avatar_clip.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace marionette::synthesizer {

struct pose_player_settings {
  double return_time = 0.5;     // seconds to ease from the last played pose back to idle
  double blend_in_time = 0.15;  // seconds to ease from the current pose into a new clip
};

// A relaxed standing pose on the avatar skeleton (arms lowered 70 degrees from the T-pose).
avatar_frame relaxed_pose();

class pose_player {
 public:
  explicit pose_player(pose_player_settings s = {});

  void set_settings(const pose_player_settings& s) { settings_ = s; }
  void set_idle(std::shared_ptr<const avatar_clip> loop);  // nullptr = relaxed_pose()

  // Starts (or, with keep_phase, swaps in) a motion at sensor time t.
  void play(std::shared_ptr<const avatar_clip> motion, std::string tag, double t, double rate,
            bool keep_phase);
  void stop(double t);  // return to idle from wherever the motion is
  void set_rate(double rate) { rate_ = rate; }
  // Orientation modulation: an extra local rotation on one bone (-1 = none).
  void set_offset(int bone, const quat& offset) {
    offset_bone_ = bone;
    offset_ = offset;
  }
  // Live puppetry: rotations pre-multiplied onto bones' local rotations this frame and after.
  void set_puppet(const std::vector<std::pair<int, quat>>& rotations) { puppet_ = rotations; }

  // The pose at sensor time t (t never goes back; a smaller t is treated as no time passing).
  avatar_frame advance(double t);

  bool playing() const { return motion_ != nullptr; }
  const std::string& tag() const { return tag_; }
  double phase() const { return phase_; }
  double rate() const { return rate_; }

 private:
  avatar_frame idle_at(double t) const;

  pose_player_settings settings_;
  std::shared_ptr<const avatar_clip> idle_;
  std::shared_ptr<const avatar_clip> motion_;
  std::string tag_;
  double rate_ = 1.0;
  double phase_ = 0.0;
  double last_t_ = 0.0;
  bool started_ = false;
  double transition_start_ = -1e300;  // sensor time of the last blend-in or return start
  avatar_frame from_;                 // pose at that moment
  avatar_frame last_;
  int offset_bone_ = -1;
  quat offset_ = quat::Identity();
  std::vector<std::pair<int, quat>> puppet_;
};

}  // namespace marionette::synthesizer
