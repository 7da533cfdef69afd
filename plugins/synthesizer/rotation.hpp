// Rotation helpers shared by the synthesizer: Euler channels of BVH files, the rotation vector
// (exponential map) used as the smooth parameterisation for ICA, and sign continuity.
// Free functions only; thread-safe.
#pragma once

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>

namespace marionette::synthesizer {

using quat = Eigen::Quaterniond;
using vec3 = Eigen::Vector3d;

constexpr double deg_per_rad = 180.0 / std::numbers::pi;
constexpr double rad_per_deg = std::numbers::pi / 180.0;

// Rotation about one principal axis (0 = x, 1 = y, 2 = z) by angle radians.
inline quat axis_rotation(int axis, double angle) { return quat(Eigen::AngleAxisd(angle, vec3::Unit(axis))); }

// q or -q, whichever is nearer to reference (same rotation; keeps curves continuous in sign).
inline quat same_hemisphere(const quat& q, const quat& reference) {
  return q.dot(reference) < 0.0 ? quat(-q.w(), -q.x(), -q.y(), -q.z()) : q;
}

// Rotation vector (axis * angle, radians) of q, the angle in [0, 2*pi): q and -q give different
// vectors, so a sign-continuous quaternion curve gives a continuous vector curve.
inline vec3 rotation_vector(const quat& q) {
  const vec3 v = q.vec();
  const double s = v.norm();
  if (s < 1e-300) return 2.0 * v;  // tiny angle: axis*angle ~ 2*v
  const double angle = 2.0 * std::atan2(s, q.w());
  return v * (angle / s);
}

// Inverse of rotation_vector().
inline quat from_rotation_vector(const vec3& r) {
  const double angle = r.norm();
  if (angle < 1e-300) return quat(1.0, 0.5 * r.x(), 0.5 * r.y(), 0.5 * r.z()).normalized();
  const vec3 axis = r / angle;
  const double s = std::sin(0.5 * angle);
  return quat(std::cos(0.5 * angle), axis.x() * s, axis.y() * s, axis.z() * s);
}

// Angle between two rotations, radians, accurate near zero (uses atan2, not acos).
inline double rotation_distance(const quat& a, const quat& b) {
  const quat d = a.conjugate() * b;
  return 2.0 * std::atan2(d.vec().norm(), std::abs(d.w()));
}

}  // namespace marionette::synthesizer
