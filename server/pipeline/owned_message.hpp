// A deep copy of a mar_message, so that a message emitted on a source's own thread can wait in
// the pipeline's queue after the emitting call returned. Move-only; not shared between threads
// while in use.
#pragma once

#include <marionette/plugin.h>

#include <string>
#include <vector>

namespace marionette::pipeline {

class owned_message {
 public:
  explicit owned_message(const mar_message& message);
  owned_message(owned_message&& other) noexcept;
  owned_message& operator=(owned_message&&) = delete;
  owned_message(const owned_message&) = delete;

  // The copy, as a message whose pointers point into this object.
  const mar_message& view() const { return message_; }

 private:
  void rebind();

  mar_message message_{};
  union {
    mar_imu_sample imu;
    mar_motion_sample motion;
    mar_gesture_event gesture;
    mar_pose_frame pose;
  } data_{};
  std::string name_;                          // gesture class name
  std::vector<std::string> candidate_names_;  // gesture candidates
  std::vector<mar_gesture_candidate> candidates_;
  std::vector<double> rotations_;  // pose, 4 per bone
};

}  // namespace marionette::pipeline
