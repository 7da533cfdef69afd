#include "gyro_bias_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::fusion {

namespace {

mat3 multiply(const mat3& a, const mat3& b) {
  mat3 c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return c;
}

mat3 transpose(const mat3& a) { return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]}; }

mat3 inverse(const mat3& a) {
  const double c0 = a[4] * a[8] - a[5] * a[7];
  const double c1 = a[5] * a[6] - a[3] * a[8];
  const double c2 = a[3] * a[7] - a[4] * a[6];
  const double det = a[0] * c0 + a[1] * c1 + a[2] * c2;
  const double s = 1.0 / det;
  return {c0 * s, (a[2] * a[7] - a[1] * a[8]) * s, (a[1] * a[5] - a[2] * a[4]) * s,
          c1 * s, (a[0] * a[8] - a[2] * a[6]) * s, (a[2] * a[3] - a[0] * a[5]) * s,
          c2 * s, (a[1] * a[6] - a[0] * a[7]) * s, (a[0] * a[4] - a[1] * a[3]) * s};
}

vec3 apply(const mat3& a, const vec3& v) {
  return {a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
          a[6] * v[0] + a[7] * v[1] + a[8] * v[2]};
}

double clamp(double v, double limit) { return std::clamp(v, -limit, limit); }

}  // namespace

gyro_bias_estimator::gyro_bias_estimator(const robust_settings& settings) : settings_(&settings) { reset(); }

void gyro_bias_estimator::set_period(double ts) {
  ts_ = ts;
  const robust_settings& s = *settings_;
  const double sigma_init = s.bias_sigma_init * rad_to_deg;
  p0_ = sigma_init * sigma_init;
  // Process noise: the variance regrows from 0 to (0.1 deg/s)^2 over the forgetting time.
  v_ = 0.01 * ts / s.bias_forgetting_time;
  // Measurement noise chosen so that the steady-state uncertainty equals the sigma of each case.
  const double sm = s.bias_sigma_motion * rad_to_deg, sr = s.bias_sigma_rest * rad_to_deg;
  const double p_motion = sm * sm, p_rest = sr * sr;
  w_motion_ = p_motion * p_motion / v_ + p_motion;
  w_vertical_ = w_motion_ / std::max(s.bias_vertical_forgetting, 1e-10);
  w_rest_ = p_rest * p_rest / v_ + p_rest;
  const auto c = butterworth_coefficients(cutoff_from_time_constant(s.tau_accel), ts);
  const auto warmup = static_cast<std::size_t>(std::max(1.0, s.tau_accel / ts));
  r_lp_.configure(c, warmup);
  rb_lp_.configure(c, warmup);
}

void gyro_bias_estimator::update(const quat& q6, const vec3& accel_earth, bool rest, const vec3& gyro_lp) {
  const robust_settings& s = *settings_;
  if (!s.bias_in_motion && !s.bias_at_rest) return;
  mat3 r = to_matrix(q6);
  // R b, horizontal part: what the current bias estimate contributes to the earth-frame rate.
  const std::array<double, 2> rb{r[0] * bias_[0] + r[1] * bias_[1] + r[2] * bias_[2],
                                 r[3] * bias_[0] + r[4] * bias_[1] + r[5] * bias_[2]};
  // Both are low-passed like the acceleration, so that they match the time scale of the
  // inclination error they are compared with.
  r = r_lp_.step(r);
  const auto rb_lp = rb_lp_.step(rb);

  // Prediction: the bias may drift, its uncertainty grows (up to the prior).
  for (int i : {0, 4, 8})
    if (p_[i] < p0_) p_[i] += v_;

  if (rest && s.bias_at_rest) {
    correct_direct(gyro_lp - bias_, w_rest_);
  } else if (s.bias_in_motion && ts_ > 0.0) {
    // The rate that would have removed the inclination disagreement in one sample, expressed as
    // a measurement of R b (earth frame x and y; z is not observed).
    const vec3 rbias = apply(r, bias_);
    const vec3 e{-accel_earth[1] / ts_ + rb_lp[0] - rbias[0], accel_earth[0] / ts_ + rb_lp[1] - rbias[1],
                 -rbias[2]};
    correct(r, e, {w_motion_, w_motion_, w_vertical_});
  }
}

void gyro_bias_estimator::correct(const mat3& h, vec3 e, const vec3& w) {
  const double clip = settings_->bias_clip;
  for (double& v : e) v = clamp(v, clip);
  // P is symmetric, so H P = (P Hᵀ)ᵀ and the update needs only P Hᵀ:
  // S = H P Hᵀ + W, K = P Hᵀ S⁻¹, b += K e, P -= K (P Hᵀ)ᵀ.
  const mat3 pht = multiply(p_, transpose(h));
  mat3 s = multiply(h, pht);
  s[0] += w[0];
  s[4] += w[1];
  s[8] += w[2];
  const mat3 k = multiply(pht, inverse(s));
  bias_ = bias_ + apply(k, e);
  const mat3 kph = multiply(k, transpose(pht));
  for (int i = 0; i < 9; ++i) p_[i] -= kph[i];
  // Keep P exactly symmetric against rounding.
  p_[1] = p_[3] = 0.5 * (p_[1] + p_[3]);
  p_[2] = p_[6] = 0.5 * (p_[2] + p_[6]);
  p_[5] = p_[7] = 0.5 * (p_[5] + p_[7]);
  for (double& b : bias_) b = clamp(b, clip);
}

void gyro_bias_estimator::correct_direct(vec3 e, double w) {
  const double clip = settings_->bias_clip;
  for (double& v : e) v = clamp(v, clip);
  // H = I: S = P + w I, K = P S⁻¹, P -= K P.
  mat3 s = p_;
  s[0] += w;
  s[4] += w;
  s[8] += w;
  const mat3 k = multiply(p_, inverse(s));
  bias_ = bias_ + apply(k, e);
  const mat3 kp = multiply(k, p_);
  for (int i = 0; i < 9; ++i) p_[i] -= kp[i];
  p_[1] = p_[3] = 0.5 * (p_[1] + p_[3]);
  p_[2] = p_[6] = 0.5 * (p_[2] + p_[6]);
  p_[5] = p_[7] = 0.5 * (p_[5] + p_[7]);
  for (double& b : bias_) b = clamp(b, clip);
}

double gyro_bias_estimator::sigma() const {
  return std::sqrt(std::max({p_[0], p_[4], p_[8], 0.0})) * deg_to_rad;
}

void gyro_bias_estimator::restore(const vec3& bias, double sigma) {
  const double clip = settings_->bias_clip;
  for (int i = 0; i < 3; ++i) bias_[i] = clamp(bias[i], clip);
  const double sd = std::max(sigma, 0.0) * rad_to_deg;
  p_ = {sd * sd, 0, 0, 0, sd * sd, 0, 0, 0, sd * sd};
}

void gyro_bias_estimator::reset() {
  bias_ = {};
  const double sd = settings_->bias_sigma_init * rad_to_deg;
  p_ = {sd * sd, 0, 0, 0, sd * sd, 0, 0, 0, sd * sd};
  r_lp_.reset();
  rb_lp_.reset();
}

}  // namespace marionette::fusion
