#include "relative_rotation.hpp"

#include <quaternion.hpp>  // the fusion stage's quaternion algebra

namespace marionette::recognizer {

namespace {

fusion::quat as_quat(const orientation_quat& q) { return {q[0], q[1], q[2], q[3]}; }

}  // namespace

orientation_quat quat_from_euler(const vec3& euler) {
  const fusion::quat q = fusion::from_euler(euler);
  return {q.w, q.x, q.y, q.z};
}

vec3 rotation_since(const orientation_quat& start, const orientation_quat& now) {
  return fusion::to_rotation_vector(fusion::conjugate(as_quat(start)) * as_quat(now));
}

vec3 up_in_sensor(const orientation_quat& q) {
  // The earth's +z taken back into the sensor frame (q maps sensor to earth).
  return fusion::rotate(fusion::conjugate(as_quat(q)), vec3{0.0, 0.0, 1.0});
}

}  // namespace marionette::recognizer
