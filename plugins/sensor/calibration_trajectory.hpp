// Scripted calibration motions with known ground truth: what a user does for the calibration
// procedures, so that they can be tested on the synthetic sensor and played by the simulator.
// The hand turns in place (no translation: the accelerometer reads gravity alone). Scripts:
//   "still"    10 s at rest, level
//   "turn"     a level, slow 360 degree turn about the vertical over 30 s, a still second at each end
//   "tumble"   40 s through all orientations (six rolls about east while turning once about the
//              vertical, so the field and gravity sweep the whole sphere), a still second at each end
//   "six-pose" each axis up and then down (+z, +x, -z, -x, +y, -y), held 5 s each, a few degrees off
//              the axis as a hand holds it, with 2 s smooth turns between and back to the first
// The body angular velocity is the exact derivative of the orientation. Immutable after
// construction: thread-safe.
#pragma once

#include "sensor/gesture_trajectory.hpp"

#include <array>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::sensor {

class calibration_trajectory {
 public:
  // Throws std::invalid_argument listing the scripts when name is unknown.
  explicit calibration_trajectory(std::string_view name);

  static const std::vector<std::string>& scripts();

  const std::string& name() const { return name_; }
  double duration() const;  // one cycle, s

  // The state at time t (s); beyond one cycle the script repeats (each ends where it starts).
  motion_state at(double t) const;
  // six-pose: the pose held at t, 0..5 for +x -x +y -y +z -z up, or -1 while turning (and for the
  // other scripts).
  int pose_at(double t) const;

  // six-pose: how long each pose is held and each turn between poses takes, s.
  static constexpr double pose_hold = 5.0, pose_turn = 2.0;

 private:
  enum class kind { still, turn, tumble, six_pose };

  std::string name_;
  kind kind_;
  Eigen::Quaterniond q0_;                    // start orientation
  std::array<Eigen::Quaterniond, 6> poses_;  // six-pose, in the order held
  std::array<int, 6> pose_index_{};          // their axis, as pose_at() numbers it
  Eigen::Vector3d origin_{0.0, 0.3, 1.2};
};

}  // namespace marionette::sensor
