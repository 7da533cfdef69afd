#include "robust_filter.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::fusion {

namespace {
constexpr double pi = 3.14159265358979323846;
double wrap_angle(double a) {
  if (a > pi) return a - 2.0 * pi;
  if (a < -pi) return a + 2.0 * pi;
  return a;
}
bool usable(const vec3& v) {
  const double n2 = dot(v, v);
  return n2 > 0.0 && std::isfinite(n2);
}
}  // namespace

robust_filter::robust_filter(const robust_settings& settings)
    : settings_(settings), rest_(settings_), bias_(settings_), mag_dist_(settings_) {}

void robust_filter::set_period(double ts) {
  ts_ = ts;
  accel_lp_.configure(butterworth_coefficients(cutoff_from_time_constant(settings_.tau_accel), ts),
                      static_cast<std::size_t>(std::max(1.0, settings_.tau_accel / ts)));
  rest_.set_period(ts);
  bias_.set_period(ts);
  mag_dist_.set_period(ts);
  k_mag_ = settings_.tau_mag > 0.0 ? 1.0 - std::exp(-ts / settings_.tau_mag) : 1.0;
}

void robust_filter::update(const vec3& gyro, const vec3& accel, const vec3* mag, double dt) {
  if (!started_) {
    set_period(nominal_period);
    started_ = true;
  }
  if (period_.update(dt)) set_period(period_.period());
  const bool step = dt > 0.0 && dt <= max_gap && std::isfinite(dt);
  update_gyro(gyro, step ? dt : 0.0);
  const double elapsed = step ? dt : 0.0;
  if (usable(accel)) update_accel(accel, elapsed);
  mag_used_ = false;
  if (mag != nullptr && usable(*mag)) update_mag(*mag, elapsed);
}

void robust_filter::update_gyro(const vec3& gyro, double dt) {
  rest_.update_gyro(gyro);
  if (!(dt > 0.0)) return;
  const vec3 omega = gyro - bias_.bias();
  gyr_quat_ = normalized(gyr_quat_ * from_rotation_vector(omega, dt));
}

void robust_filter::update_accel(const vec3& accel, double dt) {
  rest_.update_accel(accel, dt);
  // Acceleration in the almost-inertial frame, low-passed there: translations average out.
  const vec3 accel_i = accel_lp_.step(rotate(gyr_quat_, accel));
  // Into the heading-free earth frame with the current inclination correction.
  const vec3 a = normalized(rotate(acc_quat_, accel_i));
  // Smallest rotation taking a onto the vertical (about the horizontal axis a x z).
  const double qw = std::sqrt(std::max(0.0, 0.5 * (a[2] + 1.0)));
  const quat correction =
      qw > 1e-6 ? quat{qw, 0.5 * a[1] / qw, -0.5 * a[0] / qw, 0.0} : quat{0.0, 1.0, 0.0, 0.0};
  acc_quat_ = normalized(correction * acc_quat_);
  bias_.update(orientation_6d(), a, rest_.at_rest(), rest_.gyro_lowpassed());
}

void robust_filter::update_mag(const vec3& mag, double dt) {
  const vec3 m = rotate(orientation_6d(), mag);
  if (settings_.mag_rejection) mag_dist_.update(m, rest_.gyro_lowpassed(), dt);
  // Heading disagreement: the horizontal field should point north (+y in ENU).
  const double disagreement = wrap_angle(std::atan2(m[0], m[1]) - delta_);
  double k = k_mag_;
  if (settings_.mag_rejection) k = mag_dist_.gain(k, dt);
  // Fast start: a gain of at least 1/N for the N-th sample, i.e. the mean of the first headings,
  // until the regular time constant takes over.
  if (k_mag_init_ > 0.0) {
    k = std::max(k, k_mag_init_);
    k_mag_init_ = k_mag_init_ / (k_mag_init_ + 1.0);
    if (k_mag_init_ * settings_.tau_mag < ts_) k_mag_init_ = 0.0;
  }
  delta_ = wrap_angle(delta_ + k * disagreement);
  mag_used_ = k > 0.0;
}

void robust_filter::reset(bool keep_gyro_bias) {
  period_.reset();
  ts_ = 0.0;
  gyr_quat_ = acc_quat_ = {};
  delta_ = 0.0;
  accel_lp_.reset();
  rest_.reset();
  const vec3 keep_bias = bias_.bias();
  const double keep_sigma = bias_.sigma();
  bias_.reset();
  if (keep_gyro_bias) bias_.restore(keep_bias, keep_sigma);
  mag_dist_.reset();
  k_mag_init_ = 1.0;
  started_ = mag_used_ = false;
}

}  // namespace marionette::fusion
