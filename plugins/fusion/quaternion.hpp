// Small quaternion and 3-vector algebra for the fusion filters (Hamilton convention, w x y z,
// q rotates a sensor-frame vector into the earth frame: v_e = q ⊗ v_s ⊗ q*). Header-only and
// allocation-free so the per-sample updates stay fast. Plain values: thread-safe.
#pragma once

#include <array>
#include <cmath>

namespace marionette::fusion {

using vec3 = std::array<double, 3>;

inline constexpr double deg_to_rad = 3.14159265358979323846 / 180.0;
inline constexpr double rad_to_deg = 180.0 / 3.14159265358979323846;

inline double dot(const vec3& a, const vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline double norm(const vec3& a) { return std::sqrt(dot(a, a)); }
inline vec3 cross(const vec3& a, const vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline vec3 operator+(const vec3& a, const vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline vec3 operator-(const vec3& a, const vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline vec3 operator*(double s, const vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
// a / |a|, or a unchanged when it is zero.
inline vec3 normalized(const vec3& a) {
  const double n = norm(a);
  return n > 0.0 ? (1.0 / n) * a : a;
}

struct quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline quat operator*(const quat& a, const quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline quat conjugate(const quat& q) { return {q.w, -q.x, -q.y, -q.z}; }
inline double norm(const quat& q) { return std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z); }
inline quat normalized(const quat& q) {
  const double n = norm(q);
  if (!(n > 0.0)) return {};
  const double s = 1.0 / n;
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

// q ⊗ [0 v] ⊗ q* for a unit quaternion, without building the pure quaternion.
inline vec3 rotate(const quat& q, const vec3& v) {
  const vec3 u{q.x, q.y, q.z};
  const vec3 t = 2.0 * cross(u, v);
  return v + q.w * t + cross(u, t);
}

// Rotation by angle (rad) about the earth's vertical axis.
inline quat about_z(double angle) { return {std::cos(0.5 * angle), 0.0, 0.0, std::sin(0.5 * angle)}; }

// The rotation of angle |rate|·dt about rate's axis (the exact step of a constant angular rate).
inline quat from_rotation_vector(const vec3& rate, double dt) {
  const double n2 = dot(rate, rate);
  const double h2 = 0.25 * n2 * dt * dt;  // (half angle)^2
  double c, s;                            // cos(half), sin(half) / |rate|
  if (h2 < 2.5e-3) {
    // Taylor series to h^8 (|h| < 0.05: the truncation is below 1e-16).
    c = 1.0 - h2 / 2.0 * (1.0 - h2 / 12.0 * (1.0 - h2 / 30.0 * (1.0 - h2 / 56.0)));
    s = 0.5 * dt * (1.0 - h2 / 6.0 * (1.0 - h2 / 20.0 * (1.0 - h2 / 42.0 * (1.0 - h2 / 72.0))));
  } else {
    const double n = std::sqrt(n2);
    const double half = 0.5 * n * dt;
    c = std::cos(half);
    s = std::sin(half) / n;
  }
  return {c, s * rate[0], s * rate[1], s * rate[2]};
}

// The rotation matrix of q, row-major (v_e = R v_s).
inline std::array<double, 9> to_matrix(const quat& q) {
  const double ww = q.w * q.w, xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z, wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  return {ww + xx - yy - zz, 2 * (xy - wz), 2 * (xz + wy), 2 * (xy + wz),    ww - xx + yy - zz,
          2 * (yz - wx),     2 * (xz - wy), 2 * (yz + wx), ww - xx - yy + zz};
}

// The unit quaternion of a proper rotation matrix (row-major), by Shepperd's method.
inline quat from_matrix(const std::array<double, 9>& r) {
  const double trace = r[0] + r[4] + r[8];
  quat q;
  if (trace > 0.0) {
    const double s = 2.0 * std::sqrt(1.0 + trace);
    q = {0.25 * s, (r[7] - r[5]) / s, (r[2] - r[6]) / s, (r[3] - r[1]) / s};
  } else if (r[0] > r[4] && r[0] > r[8]) {
    const double s = 2.0 * std::sqrt(1.0 + r[0] - r[4] - r[8]);
    q = {(r[7] - r[5]) / s, 0.25 * s, (r[1] + r[3]) / s, (r[2] + r[6]) / s};
  } else if (r[4] > r[8]) {
    const double s = 2.0 * std::sqrt(1.0 + r[4] - r[0] - r[8]);
    q = {(r[2] - r[6]) / s, (r[1] + r[3]) / s, 0.25 * s, (r[5] + r[7]) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + r[8] - r[0] - r[4]);
    q = {(r[3] - r[1]) / s, (r[2] + r[6]) / s, (r[5] + r[7]) / s, 0.25 * s};
  }
  if (q.w < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
  return normalized(q);
}

// The axis times the angle of a unit quaternion, the shorter way round (angle in [0, pi]): the
// inverse of from_rotation_vector(v, 1).
inline vec3 to_rotation_vector(quat q) {
  if (q.w < 0.0) q = {-q.w, -q.x, -q.y, -q.z};
  const double s = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  // Near the identity angle / sin(angle / 2) tends to 2.
  const double k = s > 1e-9 ? 2.0 * std::atan2(s, q.w) / s : 2.0;
  return {k * q.x, k * q.y, k * q.z};
}

// The quaternion of roll, pitch, yaw (the ZYX sequence of to_euler): its inverse.
inline quat from_euler(const vec3& euler) {
  const double cr = std::cos(0.5 * euler[0]), sr = std::sin(0.5 * euler[0]);
  const double cp = std::cos(0.5 * euler[1]), sp = std::sin(0.5 * euler[1]);
  const double cy = std::cos(0.5 * euler[2]), sy = std::sin(0.5 * euler[2]);
  return {cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
          cr * cp * sy - sr * sp * cy};
}

// Roll, pitch, yaw (aerospace ZYX sequence: q = yaw about z, then pitch about y, then roll about x).
inline vec3 to_euler(const quat& q) {
  const double roll = std::atan2(2.0 * (q.w * q.x + q.y * q.z), 1.0 - 2.0 * (q.x * q.x + q.y * q.y));
  const double s = 2.0 * (q.w * q.y - q.z * q.x);
  const double pitch = std::asin(s > 1.0 ? 1.0 : (s < -1.0 ? -1.0 : s));
  const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  return {roll, pitch, yaw};
}

}  // namespace marionette::fusion
