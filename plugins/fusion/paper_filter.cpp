#include "paper_filter.hpp"

namespace marionette::fusion {

vec3 paper_filter::reference_field(const quat& q, const vec3& m) {
  const vec3 h = rotate(q, m);                               // eq (5): H = q ⊗ M ⊗ q*
  return {std::sqrt(h[0] * h[0] + h[1] * h[1]), 0.0, h[2]};  // eq (6): B = [√(hx²+hy²), 0, hz]
}

vec3 paper_filter::estimated_gravity(const quat& q) {
  // eq (7), with the paper's q1..q4 = w x y z
  return {2.0 * (q.x * q.z - q.w * q.y), 2.0 * (q.w * q.x + q.y * q.z),
          q.w * q.w - q.x * q.x - q.y * q.y + q.z * q.z};
}

vec3 paper_filter::estimated_field(const quat& q, const vec3& b) {
  const double bx = b[0], bz = b[2];
  // eq (8)
  return {2.0 * bx * (0.5 - q.y * q.y - q.z * q.z) + 2.0 * bz * (q.x * q.z - q.w * q.y),
          2.0 * bx * (q.x * q.y - q.w * q.z) + 2.0 * bz * (q.w * q.x + q.y * q.z),
          2.0 * bx * (q.w * q.y + q.x * q.z) + 2.0 * bz * (0.5 - q.x * q.x - q.y * q.y)};
}

vec3 paper_filter::error(const vec3& a, const vec3& g, const vec3* m, const vec3& w) {
  vec3 e = cross(a, g);                    // eq (9), gravity term
  if (m != nullptr) e = e + cross(*m, w);  // eq (9), field term
  return e;
}

quat paper_filter::integrate(const quat& q, const vec3& omega, double dt) {
  const quat w{0.0, omega[0], omega[1], omega[2]};  // eq (1)
  const quat rate = q * w;                          // eq (2), times 2
  const double h = 0.5 * dt;
  // eq (3)
  return normalized(quat{q.w + rate.w * h, q.x + rate.x * h, q.y + rate.y * h, q.z + rate.z * h});
}

quat paper_filter::from_measurement(const vec3& accel, const vec3* mag) {
  // Earth axes expressed in the body frame: z up along the specific force, x toward the
  // horizontal part of the field (magnetic north), y = z × x (west).
  const vec3 z = normalized(accel);
  vec3 x;
  if (mag != nullptr) {
    x = *mag - dot(*mag, z) * z;
  }
  if (mag == nullptr || !(norm(x) > 1e-9)) {
    // No heading reference: the body x axis projected on the horizontal plane is north.
    x = vec3{1.0, 0.0, 0.0} - z[0] * z;
    if (!(norm(x) > 1e-6)) x = vec3{0.0, 1.0, 0.0} - z[1] * z;
  }
  x = normalized(x);
  const vec3 y = cross(z, x);
  // Rows of R (body -> earth) are the earth axes in body coordinates.
  return from_matrix({x[0], x[1], x[2], y[0], y[1], y[2], z[0], z[1], z[2]});
}

quat paper_filter::reference_initial(const vec3& accel, const vec3* mag) {
  if (mag == nullptr) return from_measurement(accel, nullptr);
  const vec3 up = normalized(accel);
  const vec3 south = normalized(cross(cross(up, -1.0 * *mag), up));  // minus the horizontal field
  const vec3 east = cross(up, south);
  if (!(norm(south) > 0.5)) return from_measurement(accel, nullptr);
  // The matrix with these axes as columns, read as a quaternion.
  return from_matrix({south[0], east[0], up[0], south[1], east[1], up[1], south[2], east[2], up[2]});
}

void paper_filter::update(const vec3& gyro, const vec3& accel, const vec3* mag, double dt) {
  const double an = norm(accel);
  const bool have_accel = an > 0.0 && std::isfinite(an);
  vec3 m_unit{};
  const vec3* m = nullptr;
  if (mag != nullptr) {
    const double mn = norm(*mag);
    if (mn > 0.0 && std::isfinite(mn)) {
      m_unit = (1.0 / mn) * *mag;  // eq (4), normalised
      m = &m_unit;
    }
  }
  if (!initialised_) {
    if (!have_accel) return;
    q_ = settings_.init == paper_init::reference ? reference_initial(accel, m) : from_measurement(accel, m);
    initialised_ = true;
    return;
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) return;

  vec3 omega = gyro;
  if (have_accel) {
    const vec3 a = (1.0 / an) * accel;
    const vec3 g = estimated_gravity(q_);
    vec3 w{};
    if (m != nullptr) w = estimated_field(q_, reference_field(q_, *m));
    const vec3 e = error(a, g, m, w);
    // eq (10): U = K_p E + K_i J, J_t = J_{t-1} + E Δt when K_i > 0 (else 0)
    if (settings_.ki > 0.0) {
      j_ = j_ + dt * e;
    } else {
      j_ = {};
    }
    omega = omega + settings_.kp * e + settings_.ki * j_;
  }
  q_ = integrate(q_, omega, dt);
}

quat paper_filter::orientation_enu() const {
  // North-west-up to east-north-up: the earth frame turns by +90 degrees about z.
  constexpr double c = 0.70710678118654752440;
  return quat{c, 0.0, 0.0, c} * q_;
}

void paper_filter::reset() {
  q_ = {};
  j_ = {};
  initialised_ = false;
}

}  // namespace marionette::fusion
