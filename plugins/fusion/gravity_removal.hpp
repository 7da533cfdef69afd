// Gravity removal (paper equations 11 and 12): the specific force rotated into the earth frame
// minus gravity G, and the same in the sensor frame. Pure functions: thread-safe.
#pragma once

#include "quaternion.hpp"

namespace marionette::fusion {

// eq (11) and (12): a_e = q ⊗ a_s ⊗ q*, accel = a_e - G with G = [0 0 g] (ENU, z up).
inline vec3 linear_acceleration_earth(const quat& q, const vec3& accel, double g) {
  vec3 a = rotate(q, accel);
  a[2] -= g;
  return a;
}

// The same in the sensor frame: a_s - q* ⊗ G ⊗ q.
inline vec3 linear_acceleration_body(const quat& q, const vec3& accel, double g) {
  return accel - rotate(conjugate(q), vec3{0.0, 0.0, g});
}

}  // namespace marionette::fusion
