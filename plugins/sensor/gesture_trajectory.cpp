#include "sensor/gesture_trajectory.hpp"

#include <cmath>
#include <stdexcept>

namespace marionette::sensor {
namespace {

constexpr double pi = 3.14159265358979323846;

// A bump 0 -> 1 -> 0 over tau in [0,1]: b = 64 u^3 with u = tau (1 - tau); b, b', b'' vanish at
// both ends. Derivatives are with respect to tau.
struct profile {
  double value, d1, d2;
};
profile bump(double tau) {
  const double u = tau * (1.0 - tau), du = 1.0 - 2.0 * tau, ddu = -2.0;
  return {64.0 * u * u * u, 64.0 * 3.0 * u * u * du, 64.0 * (6.0 * u * du * du + 3.0 * u * u * ddu)};
}
// A minimum-jerk ramp 0 -> 1: s = 10 tau^3 - 15 tau^4 + 6 tau^5.
profile ramp(double tau) {
  const double t2 = tau * tau, t3 = t2 * tau;
  return {10 * t3 - 15 * t3 * tau + 6 * t3 * t2, 30 * t2 - 60 * t3 + 30 * t3 * tau,
          60 * tau - 180 * t2 + 120 * t3};
}

Eigen::Quaterniond yaw(double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
}

}  // namespace

const std::vector<std::string>& gesture_trajectory::scripts() {
  static const std::vector<std::string> names{"punch", "kick", "circle", "idle"};
  return names;
}

gesture_trajectory::gesture_trajectory(std::string_view name) : name_(name) {
  // The sensor starts turned 30 degrees left of north, so every axis of the magnetometer sees
  // the field change as the hand moves.
  q0_ = yaw(30.0 * pi / 180.0);
  if (name == "punch") {
    kind_ = kind::punch;
    length_ = 0.5;
    axis_ = Eigen::Vector3d::UnitY();  // a twist about the forearm
  } else if (name == "kick") {
    kind_ = kind::kick;
    length_ = 0.8;
    axis_ = Eigen::Vector3d::UnitX();  // the swing turns the hand with it
  } else if (name == "circle") {
    kind_ = kind::circle;
    length_ = 1.5;
    axis_ = Eigen::Vector3d(0.0, 1.0, 0.0);
  } else if (name == "idle") {
    kind_ = kind::idle;
    length_ = 1.0;
    axis_ = Eigen::Vector3d::UnitZ();
  } else {
    throw std::invalid_argument("unknown script \"" + std::string(name) +
                                "\" (expected punch, kick, circle or idle)");
  }
}

// theta(t) and its time derivatives, for tau in [0,1] of a gesture lasting length_ seconds.
gesture_trajectory::angle gesture_trajectory::theta(double tau) const {
  const double k1 = 1.0 / length_, k2 = k1 * k1;
  switch (kind_) {
    case kind::punch: {
      const profile b = bump(tau);
      const double amplitude = 0.6;  // rad of wrist twist at full reach
      return {amplitude * b.value, amplitude * b.d1 * k1, amplitude * b.d2 * k2};
    }
    case kind::kick: {
      const profile b = bump(tau);
      const double amplitude = 1.2;  // rad of swing
      return {amplitude * b.value, amplitude * b.d1 * k1, amplitude * b.d2 * k2};
    }
    case kind::circle: {
      const profile s = ramp(tau);
      return {2 * pi * s.value, 2 * pi * s.d1 * k1, 2 * pi * s.d2 * k2};
    }
    case kind::idle:
      return {};
  }
  return {};
}

// Position from the gesture's phase; the second derivative follows from the chain rule.
void gesture_trajectory::place(double tau, angle phase, motion_state& s) const {
  const double k1 = 1.0 / length_, k2 = k1 * k1;
  s.position = origin_;
  s.velocity.setZero();
  s.acceleration.setZero();
  switch (kind_) {
    case kind::punch: {  // 0.35 m straight ahead (along the forearm) and back
      const Eigen::Vector3d forward = q0_ * Eigen::Vector3d::UnitY();
      const profile b = bump(tau);
      s.position += 0.35 * b.value * forward;
      s.velocity = 0.35 * b.d1 * k1 * forward;
      s.acceleration = 0.35 * b.d2 * k2 * forward;
      break;
    }
    case kind::kick: {  // a pendulum of radius r about a pivot above the rest position
      const double r = 0.6, a = phase.value, da = phase.rate, dda = phase.accel;
      const Eigen::Vector3d pivot = origin_ + Eigen::Vector3d(0, 0, r);
      const Eigen::Vector3d e1 = q0_ * Eigen::Vector3d::UnitY();  // forward, horizontal
      const Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ();
      s.position = pivot + r * (std::sin(a) * e1 - std::cos(a) * e2);
      const Eigen::Vector3d tangent = std::cos(a) * e1 + std::sin(a) * e2;
      const Eigen::Vector3d inward = -std::sin(a) * e1 + std::cos(a) * e2;
      s.velocity = r * da * tangent;
      s.acceleration = r * dda * tangent + r * da * da * inward;
      break;
    }
    case kind::circle: {  // radius 0.25 m in the vertical plane facing the sensor's forward
      const double r = 0.25, a = phase.value, da = phase.rate, dda = phase.accel;
      const Eigen::Vector3d e1 = q0_ * Eigen::Vector3d::UnitX();  // sideways, horizontal
      const Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ();
      s.position = origin_ + r * ((std::cos(a) - 1.0) * e1 + std::sin(a) * e2);
      const Eigen::Vector3d d = -std::sin(a) * e1 + std::cos(a) * e2;
      const Eigen::Vector3d dd = -std::cos(a) * e1 - std::sin(a) * e2;
      s.velocity = r * da * d;
      s.acceleration = r * dda * d + r * da * da * dd;
      break;
    }
    case kind::idle:
      break;
  }
  (void)tau;
}

motion_state gesture_trajectory::at(double t) const {
  const double cycle = duration();
  double local = std::fmod(t, cycle);
  if (local < 0) local += cycle;
  motion_state s;
  const bool in_gesture = local >= lead_ && local < lead_ + length_;
  const double tau = in_gesture ? (local - lead_) / length_ : 0.0;
  const angle phase = in_gesture ? theta(tau) : angle{};
  s.button = in_gesture && kind_ != kind::idle;
  s.q = (q0_ * Eigen::Quaterniond(Eigen::AngleAxisd(phase.value, axis_))).normalized();
  s.angular_velocity = axis_ * phase.rate;
  place(tau, phase, s);
  return s;
}

}  // namespace marionette::sensor
