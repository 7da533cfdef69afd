// Orientation relative to a gesture's start, as a rotation vector: heading-free (it does not
// depend on where the user faces) and free of the Euler angles' wrap and gimbal-lock jumps.
// Plain functions on values; thread-safe.
#pragma once

#include <array>

#include "motion_frame.hpp"

namespace marionette::recognizer {

// A unit quaternion w, x, y, z (sensor to earth, like the fusion stage's q).
using orientation_quat = std::array<double, 4>;

// The quaternion of roll, pitch, yaw (aerospace ZYX, the fusion stage's Euler angles): the
// motion samples carry the angles, so the rotation is rebuilt from them exactly.
orientation_quat quat_from_euler(const vec3& euler);

// The rotation from the start orientation to `now`, as a rotation vector (axis times angle,
// rad) in the sensor frame of the start: what the hand did, whichever way it faced.
vec3 rotation_since(const orientation_quat& start, const orientation_quat& now);

// The earth's up direction seen in the sensor frame of orientation q (a unit vector): the
// hand's tilt against gravity, heading-free and with no Euler singularity.
vec3 up_in_sensor(const orientation_quat& q);

}  // namespace marionette::recognizer
