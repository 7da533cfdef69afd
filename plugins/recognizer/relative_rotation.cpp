#include "relative_rotation.hpp"

#include <cmath>

namespace marionette::recognizer {

namespace {

orientation_quat quat_product(const orientation_quat& a, const orientation_quat& b) {
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

orientation_quat quat_conjugate(const orientation_quat& q) { return {q[0], -q[1], -q[2], -q[3]}; }

// Axis times angle of a unit quaternion, the shorter way round (angle in [0, pi]).
vec3 rotation_vector_of(orientation_quat q) {
  if (q[0] < 0.0)
    for (double& c : q) c = -c;
  const double s = std::sqrt(q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  // Near the identity angle / sin(angle / 2) tends to 2.
  const double k = s > 1e-9 ? 2.0 * std::atan2(s, q[0]) / s : 2.0;
  return {k * q[1], k * q[2], k * q[3]};
}

}  // namespace

orientation_quat quat_from_euler(const vec3& euler) {
  const double cr = std::cos(0.5 * euler[0]), sr = std::sin(0.5 * euler[0]);
  const double cp = std::cos(0.5 * euler[1]), sp = std::sin(0.5 * euler[1]);
  const double cy = std::cos(0.5 * euler[2]), sy = std::sin(0.5 * euler[2]);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}

vec3 rotation_since(const orientation_quat& start, const orientation_quat& now) {
  return rotation_vector_of(quat_product(quat_conjugate(start), now));
}

vec3 up_in_sensor(const orientation_quat& q) {
  // Third row of the sensor-to-earth rotation matrix: R^T (0, 0, 1).
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)};
}

}  // namespace marionette::recognizer
