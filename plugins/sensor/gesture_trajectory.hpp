// Scripted hand trajectories with known ground truth, for the simulator and for tests that need
// physically consistent synthetic IMU data.
#pragma once

#include <Eigen/Geometry>

#include <string>
#include <string_view>
#include <vector>

namespace marionette::sensor {

// The true motion of the hand at one instant. Frames: earth ENU (x east, y north, z up); body =
// the sensor frame. q rotates body vectors into earth (v_earth = q * v_body).
struct motion_state {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // body frame, rad/s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();          // earth frame, m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // earth frame, m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();      // earth frame, m/s^2 (no gravity)
  bool button = false;                                         // the gesture button is held
};

// One cycle of a scripted gesture: `lead` seconds at rest, the gesture (button held), `tail`
// seconds at rest. Orientation is q0 * rotation(axis, theta(t)) about a fixed body axis, so the
// body angular velocity is exactly axis * theta'(t); position and its derivatives are analytic.
// Every profile starts and ends with zero velocity and acceleration, so cycles join smoothly.
// Scripts: "punch" (forward thrust and back, with a wrist twist), "kick" (a pendulum swing
// forward and up and back), "circle" (a vertical circle, the hand turning with it), "idle".
// Immutable after construction: thread-safe.
class gesture_trajectory {
 public:
  // Throws std::invalid_argument listing the scripts when name is unknown.
  explicit gesture_trajectory(std::string_view name);

  static const std::vector<std::string>& scripts();

  const std::string& name() const { return name_; }
  double duration() const { return lead_ + length_ + tail_; }  // one cycle, s
  double gesture_start() const { return lead_; }
  double gesture_end() const { return lead_ + length_; }

  // The state at time t (s); beyond one cycle the script repeats (t modulo duration()).
  motion_state at(double t) const;

 private:
  enum class kind { punch, kick, circle, idle };
  struct angle {
    double value = 0, rate = 0, accel = 0;  // theta, theta', theta''
  };
  angle theta(double tau) const;  // tau = fraction of the gesture, 0..1
  void place(double tau, angle phase, motion_state& state) const;

  std::string name_;
  kind kind_;
  double lead_ = 0.5, length_ = 0.6, tail_ = 0.5;
  Eigen::Quaterniond q0_;
  Eigen::Vector3d axis_;                   // body rotation axis (unit)
  Eigen::Vector3d origin_{0.0, 0.3, 1.2};  // rest position of the hand, m
};

}  // namespace marionette::sensor
