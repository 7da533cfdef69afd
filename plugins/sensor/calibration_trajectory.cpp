#include "sensor/calibration_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace marionette::sensor {
namespace calibration_trajectory_detail {

constexpr double pi = 3.14159265358979323846;
constexpr double deg = pi / 180.0;
constexpr double lead = 1.0;  // turn, tumble: still time at each end, s

// An angle and its first two time derivatives.
struct angle {
  double value = 0, rate = 0, accel = 0;
};

// Minimum-jerk ramp 0 -> 1 over tau in [0,1] and its derivatives (with respect to tau), and its
// integral.
double ramp(double x) { return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); }
double ramp_d1(double x) { return 30.0 * x * x * (1.0 - x) * (1.0 - x); }
double ramp_d2(double x) { return 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x); }
double ramp_integral(double x) { return x * x * x * x * (2.5 + x * (-3.0 + x)); }

// total radians over length seconds: the rate rises smoothly to a constant over `rise` seconds
// (a minimum-jerk velocity profile), holds, and falls the same way; angle, rate and acceleration
// are continuous, and zero rate and acceleration at both ends.
angle cruise(double t, double length, double rise, double total) {
  const double v = total / (length - rise);
  if (t <= 0.0) return {};
  if (t >= length) return {total, 0.0, 0.0};
  if (t < rise) {
    const double x = t / rise;
    return {v * rise * ramp_integral(x), v * ramp(x), v * ramp_d1(x) / rise};
  }
  if (t > length - rise) {
    const double x = (length - t) / rise;
    return {total - v * rise * ramp_integral(x), v * ramp(x), -v * ramp_d1(x) / rise};
  }
  return {v * (0.5 * rise + (t - rise)), v, 0.0};
}

// total radians over length seconds along the minimum-jerk ramp.
angle smooth_step(double t, double length, double total) {
  const double x = std::clamp(t / length, 0.0, 1.0);
  return {total * ramp(x), total * ramp_d1(x) / length, total * ramp_d2(x) / (length * length)};
}

Eigen::Quaterniond about(const Eigen::Vector3d& axis, double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, axis));
}

}  // namespace calibration_trajectory_detail

const std::vector<std::string>& calibration_trajectory::scripts() {
  static const std::vector<std::string> names{"still", "turn", "tumble", "six-pose"};
  return names;
}

calibration_trajectory::calibration_trajectory(std::string_view name) : name_(name) {
  namespace d = calibration_trajectory_detail;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(),
                        z = Eigen::Vector3d::UnitZ();
  // Level, turned 30 degrees left of north, as the gesture scripts start.
  q0_ = d::about(z, 30.0 * d::deg);
  if (name == "still") {
    kind_ = kind::still;
  } else if (name == "turn") {
    kind_ = kind::turn;
  } else if (name == "tumble") {
    kind_ = kind::tumble;
  } else if (name == "six-pose") {
    kind_ = kind::six_pose;
    // Each pose: a heading, the rotation that puts the axis up, and a small tilt of the hand.
    struct pose {
      int index;
      double heading_deg;
      Eigen::Quaterniond up;
      double tilt_x_deg, tilt_y_deg;
    };
    const pose list[6] = {
        {4, 30.0, Eigen::Quaterniond::Identity(), 2.0, -1.5},  // +z up
        {0, 40.0, d::about(y, -90.0 * d::deg), 1.0, 3.0},      // +x up
        {5, 20.0, d::about(x, 180.0 * d::deg), -2.5, 1.0},     // -z up
        {1, 35.0, d::about(y, 90.0 * d::deg), 3.0, 2.0},       // -x up
        {2, 25.0, d::about(x, 90.0 * d::deg), -2.5, -3.0},     // +y up
        {3, 45.0, d::about(x, -90.0 * d::deg), 2.0, 2.5},      // -y up
    };
    for (int i = 0; i < 6; ++i) {
      const pose& p = list[i];
      poses_[i] = (d::about(z, p.heading_deg * d::deg) * p.up * d::about(x, p.tilt_x_deg * d::deg) *
                   d::about(y, p.tilt_y_deg * d::deg))
                      .normalized();
      pose_index_[i] = p.index;
    }
    q0_ = poses_[0];
  } else {
    throw std::invalid_argument("unknown script \"" + std::string(name) +
                                "\" (expected still, turn, tumble or six-pose)");
  }
}

double calibration_trajectory::duration() const {
  switch (kind_) {
    case kind::still:
      return 10.0;
    case kind::turn:
      return 30.0 + 2.0 * calibration_trajectory_detail::lead;
    case kind::tumble:
      return 40.0 + 2.0 * calibration_trajectory_detail::lead;
    case kind::six_pose:
      return 6.0 * (pose_hold + pose_turn);
  }
  return 0.0;
}

int calibration_trajectory::pose_at(double t) const {
  if (kind_ != kind::six_pose) return -1;
  double local = std::fmod(t, duration());
  if (local < 0) local += duration();
  const int i = static_cast<int>(local / (pose_hold + pose_turn));
  return local - i * (pose_hold + pose_turn) < pose_hold ? pose_index_[i] : -1;
}

motion_state calibration_trajectory::at(double t) const {
  namespace d = calibration_trajectory_detail;
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), z = Eigen::Vector3d::UnitZ();
  double local = std::fmod(t, duration());
  if (local < 0) local += duration();
  motion_state s;
  s.position = origin_;
  s.q = q0_;
  Eigen::Vector3d omega_earth = Eigen::Vector3d::Zero();
  switch (kind_) {
    case kind::still:
      break;
    case kind::turn: {  // q = Rz(psi) q0
      const d::angle psi = d::cruise(local - d::lead, 30.0, 1.0, 2.0 * d::pi);
      s.q = d::about(z, psi.value) * q0_;
      omega_earth = z * psi.rate;
      break;
    }
    case kind::tumble: {  // q = Rx(beta) Rz(alpha) q0: earth rate x beta' + Rx(beta) z alpha'
      const double length = 40.0, rise = 2.0;
      const d::angle beta = d::cruise(local - d::lead, length, rise, 6.0 * 2.0 * d::pi);
      const d::angle alpha = d::cruise(local - d::lead, length, rise, 2.0 * d::pi);
      const Eigen::Quaterniond rx = d::about(x, beta.value);
      s.q = rx * d::about(z, alpha.value) * q0_;
      omega_earth = x * beta.rate + rx * z * alpha.rate;
      break;
    }
    case kind::six_pose: {  // from one pose to the next about a fixed body axis
      const int i = static_cast<int>(local / (pose_hold + pose_turn)) % 6;
      const double in_turn = local - i * (pose_hold + pose_turn) - pose_hold;
      const Eigen::Quaterniond& from = poses_[i];
      if (in_turn <= 0.0) {
        s.q = from;
        break;
      }
      const Eigen::AngleAxisd relative(from.conjugate() * poses_[(i + 1) % 6]);
      const d::angle a = d::smooth_step(in_turn, pose_turn, relative.angle());
      s.q = (from * d::about(relative.axis(), a.value)).normalized();
      s.angular_velocity = relative.axis() * a.rate;
      return s;
    }
  }
  s.q.normalize();
  s.angular_velocity = s.q.conjugate() * omega_earth;
  return s;
}

}  // namespace marionette::sensor
