#include "sensor_check/sensor_monitor.hpp"

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace marionette::sensor_check {
namespace {

using json = nlohmann::json;
using vec3 = Eigen::Vector3d;
using mat3 = Eigen::Matrix3d;

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double rad_per_deg = 0.017453292519943295;
constexpr double deg_per_rad = 57.29577951308232;

// The interval histogram's bins: [0, 10 us), then [10 us r^(k-1), 10 us r^k) with r = 1.03.
constexpr double bin_floor_s = 1e-5;
constexpr double bin_ratio = 1.03;
const double log_bin_ratio = std::log(bin_ratio);

// Filters of the stillness test, and the memory of the norms' means and of the rest statistics.
constexpr double still_fast_s = 0.05;
constexpr double still_slow_s = 0.3;
constexpr double still_deviation_s = 0.1;
constexpr double still_gyro_raw = 0.5;  // raw gyro units, until the gyro's scale is known
constexpr double norms_memory_s = 10.0;
constexpr double rest_memory_s = 60.0;
constexpr double mag_bucket_s = 10.0;
constexpr double hint_every_s = 1.0;
constexpr double max_filter_step_s = 0.25;  // a longer interval updates the filters as this one
constexpr double gap_before_median_s = 0.25;
constexpr double mag_missing_after_s = 2.0;  // no valid magnetometer sample this long: absent
constexpr double min_stream_s = 1.0;         // rate and magnetometer verdicts need this much stream

bool finite3(const double (&v)[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
vec3 to_vec(const double (&v)[3]) { return vec3(v[0], v[1], v[2]); }

// Weight of a new sample in an exponential mean with time constant tau after dt seconds.
double ew_alpha(double dt, double tau) { return 1.0 - std::exp(-dt / tau); }

// x within a relative tolerance of a (non-zero) unit factor.
bool near(double x, double unit, double tolerance) { return std::fabs(x / unit - 1.0) <= tolerance; }

std::size_t bin_of(double dt) {
  if (dt < bin_floor_s) return 0;
  const double k = 1.0 + std::floor(std::log(dt / bin_floor_s) / log_bin_ratio);
  return std::min<std::size_t>(sensor_monitor::interval_bins - 1, static_cast<std::size_t>(k));
}

json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json check(const char* id, const char* status, std::string message, std::string fix = {}) {
  return {{"id", id}, {"status", status}, {"message", std::move(message)}, {"fix", std::move(fix)}};
}

mat3 skew(const vec3& v) {
  mat3 k;
  k << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return k;
}

const char* axis_name(int i) { return i == 0 ? "x" : i == 1 ? "y" : "z"; }

// The signed permutation nearest r (each row's largest entry, its sign), if the rows pick
// distinct columns.
bool nearest_signed_permutation(const mat3& r, mat3& p) {
  p.setZero();
  bool used[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    Eigen::Index j = 0;
    r.row(i).cwiseAbs().maxCoeff(&j);
    if (used[j]) return false;
    used[j] = true;
    p(i, j) = r(i, j) < 0 ? -1.0 : 1.0;
  }
  return true;
}

// "(gy, gx, -gz)": what to send as (gx, gy, gz) so the gyro reads the true rate, for a true rate
// omega = p g (a signed permutation). `letter` names the sensor's columns.
std::string remapped(const mat3& p, char letter) {
  std::string out = "(";
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (p(i, j) == 0) continue;
      out += fmt::format("{}{}{}{}", i ? ", " : "", p(i, j) < 0 ? "-" : "", letter, axis_name(j));
    }
  }
  return out + ")";
}

}  // namespace

sensor_monitor::sensor_monitor(const monitor_settings& settings) : settings_(settings) {}

void sensor_monitor::reset() {
  const monitor_settings settings = settings_;
  *this = sensor_monitor(settings);
}

void sensor_monitor::add(const mar_imu_sample& s) {
  ++samples_;
  if (!std::isfinite(s.t) || !finite3(s.gyro) || !finite3(s.accel)) return;
  const bool restart = !has_prev_ || (s.flags & MAR_IMU_DISCONTINUITY) != 0 || s.t < prev_t_;
  const double dt = restart ? -1.0 : s.t - prev_t_;
  if (restart) {
    checkpoint_count_ = 0;
    accel_fit_.open = mag_fit_.open = false;
    hint_due_t_ = s.t;
    mag_unchanged_since_ = std::min(mag_unchanged_since_, s.t);
  }
  has_prev_ = true;
  prev_t_ = s.t;
  last_host_t_ = s.host_t;
  if (dt >= 0) {
    seconds_ += dt;
    add_interval(dt);
  }
  add_checkpoint(s);

  const double step = dt < 0 ? 0.0 : std::min(dt, max_filter_step_s);
  const vec3 a = to_vec(s.accel), w = to_vec(s.gyro);
  const vec3* m = read_mag(s, step);
  if (std::isfinite(s.temperature)) {
    temperature_seen_ = true;
    temperature_ = s.temperature;
    temperature_missing_s_ = 0;
  } else {
    temperature_missing_s_ += step;
  }
  update_rest(a, w, m, step);
  update_norms(a, w, m, s.t, step);

  // Consecutive samples pair up in a fit window unless a gap (or a new stream) parts them.
  const double gap_limit =
      intervals_.median > 0 ? settings_.gap_factor * intervals_.median : gap_before_median_s;
  const bool continuous = dt > 0 && dt <= gap_limit;
  const double g = gravity_reference();
  const bool slow = g > 0 && std::fabs(a.norm() / g - 1.0) < settings_.near_g;
  update_fit(accel_fit_, slow ? &a : nullptr, w, dt, continuous);
  const bool steady_field = m && std::fabs(m->norm() / mag_mean_ - 1.0) < settings_.near_field;
  update_fit(mag_fit_, steady_field ? m : nullptr, w, dt, continuous);
  if (s.t >= hint_due_t_) refresh_scale_hint();

  last_accel_ = a;
  last_gyro_ = w;
}

void sensor_monitor::add_interval(double dt) {
  interval_stats& h = intervals_;
  const std::size_t k = bin_of(dt);
  h.bins[k] += 1.0;
  h.bin_sums[k] += dt;
  h.mass += 1.0;
  h.n += 1.0;
  h.sum += dt;
  if (h.median > 0 && dt > settings_.gap_factor * h.median) {
    ++h.gaps;
  } else {
    h.jn += 1.0;
    h.jsum += dt;
    h.jsq += dt * dt;
  }
  h.max_now = std::max(h.max_now, dt);
  ++h.total;
  if (h.total == 8 || h.total % 64 == 0) h.median = interval_quantile(0.5);
  if (++h.since_halving >= interval_stats::halving) {
    for (double& b : h.bins) b *= 0.5;
    for (double& b : h.bin_sums) b *= 0.5;
    h.mass *= 0.5;
    h.n *= 0.5;
    h.sum *= 0.5;
    h.jn *= 0.5;
    h.jsum *= 0.5;
    h.jsq *= 0.5;
    h.max_before = h.max_now;
    h.max_now = 0;
    h.since_halving = 0;
  }
}

void sensor_monitor::add_checkpoint(const mar_imu_sample& s) {
  const double every = settings_.rate_window_s / double(rate_checkpoints - 1);
  if (checkpoint_count_ > 0) {
    const checkpoint& newest = checkpoints_[(checkpoint_head_ + rate_checkpoints - 1) % rate_checkpoints];
    if (s.t - newest.t < every) return;
  }
  checkpoints_[checkpoint_head_] = {s.t, s.host_t, samples_};
  checkpoint_head_ = (checkpoint_head_ + 1) % rate_checkpoints;
  checkpoint_count_ = std::min(checkpoint_count_ + 1, rate_checkpoints);
}

// A magnetometer sample is valid when finite, not all zero, and not the same value for longer
// than mag_constant_s (a board that sends a placeholder).
const sensor_monitor::vec3* sensor_monitor::read_mag(const mar_imu_sample& s, double step) {
  mag_fault fault = mag_fault::none;
  vec3 m = vec3::Zero();
  if (!finite3(s.mag)) {
    fault = mag_fault::not_finite;
  } else {
    m = to_vec(s.mag);
    if (m.isZero(0.0)) {
      fault = mag_fault::zero;
    } else if (!mag_previous_set_ || m != mag_previous_raw_) {
      mag_previous_raw_ = m;
      mag_previous_set_ = true;
      mag_unchanged_since_ = s.t;
    } else if (s.t - mag_unchanged_since_ > settings_.mag_constant_s) {
      fault = mag_fault::constant;
    }
  }
  if (fault != mag_fault::none) {
    mag_last_fault_ = fault;
    mag_missing_s_ += step;
    return nullptr;
  }
  mag_ever_valid_ = true;
  mag_missing_s_ = 0;
  mag_valid_s_ += step;
  last_mag_ = m;
  return &last_mag_;
}

// Still: every sensor stays within a small RMS deviation of its own low-passed value, relative
// to the vector's length for the accelerometer and magnetometer (whatever their unit), in rad/s
// for the gyro once its scale is known.
void sensor_monitor::update_rest(const vec3& a, const vec3& w, const vec3* m, double step) {
  const double a_fast = ew_alpha(step, still_fast_s), a_slow = ew_alpha(step, still_slow_s);
  const double a_dev = ew_alpha(step, still_deviation_s);
  auto rms_deviation = [&](steadiness& st, const vec3& x, bool relative, double threshold) {
    if (!st.primed) {
      // Rest has to be earned: start at twice the threshold.
      st.fast = st.slow = x;
      st.deviation = 4.0 * threshold * threshold;
      st.primed = true;
    } else {
      st.fast += a_fast * (x - st.fast);
      st.slow += a_slow * (st.fast - st.slow);
      double d2 = (st.fast - st.slow).squaredNorm();
      if (relative) d2 /= std::max(st.slow.squaredNorm(), 1e-300);
      st.deviation += a_dev * (d2 - st.deviation);
    }
    return std::sqrt(st.deviation);
  };
  const double gyro_threshold = scale_hint_ > 0 ? settings_.still_gyro_rads / scale_hint_ : still_gyro_raw;
  bool still = rms_deviation(accel_still_, a, true, settings_.still_accel) < settings_.still_accel;
  still = rms_deviation(gyro_still_, w, false, gyro_threshold) < gyro_threshold && still;
  if (m) still = rms_deviation(mag_still_, *m, true, settings_.still_mag) < settings_.still_mag && still;
  still_s_ = still ? still_s_ + step : 0.0;
  if (still_s_ < settings_.rest_settle_s) return;
  const double keep = std::exp(-step / rest_memory_s);
  rest_weight_ = keep * rest_weight_ + step;
  rest_accel_ = keep * rest_accel_ + step * a.norm();
  rest_gyro_ = keep * rest_gyro_ + step * w;
}

void sensor_monitor::update_norms(const vec3& a, const vec3& w, const vec3* m, double t, double step) {
  const double alpha = ew_alpha(step, norms_memory_s);
  if (!norms_primed_) {
    accel_mean_ = a.norm();
    gyro_mean_ = w.norm();
    norms_primed_ = true;
  } else {
    accel_mean_ += alpha * (a.norm() - accel_mean_);
    gyro_mean_ += alpha * (w.norm() - gyro_mean_);
  }
  if (!m) return;
  const double n = m->norm();
  mag_mean_ = mag_bucket_used_[0] || mag_bucket_used_[1] ? mag_mean_ + alpha * (n - mag_mean_) : n;
  if (!mag_bucket_used_[0] || t - mag_bucket_start_ >= mag_bucket_s || t < mag_bucket_start_) {
    mag_min_[1] = mag_min_[0];
    mag_max_[1] = mag_max_[0];
    mag_bucket_used_[1] = mag_bucket_used_[0];
    mag_min_[0] = mag_max_[0] = n;
    mag_bucket_used_[0] = true;
    mag_bucket_start_ = t;
  }
  mag_min_[0] = std::min(mag_min_[0], n);
  mag_max_[0] = std::max(mag_max_[0], n);
}

void sensor_monitor::update_fit(rotation_fit& fit, const vec3* v, const vec3& w, double dt, bool continuous) {
  auto open = [&](const vec3& start) {
    const double norm = start.norm();
    fit.open = norm > 0;
    fit.v0 = fit.v_prev = start;
    fit.w_prev = w;
    fit.inv_norm = norm > 0 ? 1.0 / norm : 0.0;
    fit.span = 0;
    fit.q_sum.setZero();
    fit.u_sum.setZero();
  };
  if (!v) {
    fit.open = false;
    return;
  }
  if (!fit.open || !continuous) {
    open(*v);
    return;
  }
  // Midpoint rule for the integral of dv/dt = u x omega over this interval.
  const vec3 u_mid = 0.5 * (fit.v_prev + *v) * fit.inv_norm;
  const vec3 w_mid = 0.5 * (fit.w_prev + w);
  fit.q_sum.noalias() += (dt * u_mid) * w_mid.transpose();
  fit.u_sum += dt * u_mid;
  fit.span += dt;
  fit.v_prev = *v;
  fit.w_prev = w;
  if (fit.span >= settings_.fit_window_s) {
    close_window(fit, *v);
    open(*v);
  }
}

// One window's equation dv = A x: the column of R(i, j) is (sum dt u omega_j) x e_i, that of c is
// -(sum dt u) x. Still windows add nothing (and forget nothing): they say nothing about R.
void sensor_monitor::close_window(rotation_fit& fit, const vec3& v) {
  if (still_s_ >= settings_.rest_settle_s) return;
  const vec3 dv = (v - fit.v0) * fit.inv_norm;
  Eigen::Matrix<double, 3, 12> a;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) a.col(i + 3 * j) = fit.q_sum.col(j).cross(vec3::Unit(i));
  a.block<3, 3>(0, 9) = -skew(fit.u_sum);
  const double keep = std::exp(-fit.span / settings_.fit_memory_s);
  fit.normal *= keep;
  fit.normal.noalias() += a.transpose() * a;
  fit.rhs *= keep;
  fit.rhs.noalias() += a.transpose() * dv;
  fit.dv_sq = keep * fit.dv_sq + dv.squaredNorm();
  fit.rows = keep * fit.rows + 3.0;
  fit.turned = keep * fit.turned + dv.norm();
}

void sensor_monitor::refresh_scale_hint() {
  hint_due_t_ = prev_t_ + hint_every_s;
  const char* from = nullptr;
  const scale_estimate e = chosen_scale(&from);
  scale_hint_ = e.decided ? std::fabs(e.s) : 0.0;
}

double sensor_monitor::interval_quantile(double q) const {
  const interval_stats& h = intervals_;
  if (h.mass <= 0) return nan;
  const double target = q * h.mass;
  double below = 0;
  std::size_t last = 0;
  for (std::size_t k = 0; k < interval_bins; ++k) {
    const double b = h.bins[k];
    if (b <= 0) continue;
    if (below + b >= target) return h.bin_sums[k] / b;
    below += b;
    last = k;
  }
  return h.bin_sums[last] / h.bins[last];  // rounding left the target just past the top
}

double sensor_monitor::gap_fraction() const {
  const interval_stats& h = intervals_;
  if (h.mass <= 0 || !(h.median > 0)) return 0.0;
  const double limit = settings_.gap_factor * h.median;
  double over = 0;
  for (std::size_t k = bin_of(limit) + 1; k < interval_bins; ++k) over += h.bins[k];
  return over / h.mass;
}

double sensor_monitor::jitter() const {
  const interval_stats& h = intervals_;
  if (h.jn < 2 || h.jsum <= 0) return nan;
  const double mean = h.jsum / h.jn;
  const double var = std::max(0.0, h.jsq / h.jn - mean * mean);
  return std::sqrt(var) / mean;
}

sensor_monitor::rates sensor_monitor::measured_rates() const {
  rates r{nan, nan};
  if (checkpoint_count_ == 0) return r;
  const checkpoint& oldest =
      checkpoints_[(checkpoint_head_ + rate_checkpoints - checkpoint_count_) % rate_checkpoints];
  const double n = double(samples_ - oldest.count);
  if (n < 4) return r;
  if (prev_t_ > oldest.t) r.hz = n / (prev_t_ - oldest.t);
  if (last_host_t_ > oldest.host_t) r.host_hz = n / (last_host_t_ - oldest.host_t);
  return r;
}

// |a| of gravity in the accelerometer's own unit: measured at rest once there is rest, the mean
// of |a| until then.
double sensor_monitor::gravity_reference() const {
  if (rest_weight_ >= settings_.rest_needed_s) return rest_accel_ / rest_weight_;
  return accel_mean_;
}

bool sensor_monitor::mag_absent() const {
  if (mag_ever_valid_) return mag_missing_s_ > mag_missing_after_s;
  return seconds_ >= min_stream_s;
}

sensor_monitor::rotation_fit sensor_monitor::pooled(const rotation_fit& a, const rotation_fit& b) {
  rotation_fit p;
  p.normal = a.normal + b.normal;
  p.rhs = a.rhs + b.rhs;
  p.dv_sq = a.dv_sq + b.dv_sq;
  p.rows = a.rows + b.rows;
  p.turned = a.turned + b.turned;
  return p;
}

// R = s I: the fit in (s, c), with the standard error of s from the residuals.
sensor_monitor::scale_estimate sensor_monitor::solve_scale(const rotation_fit& f,
                                                           const monitor_settings& cfg) {
  scale_estimate e;
  if (f.rows < 30) return e;
  Eigen::Matrix<double, 12, 4> t = Eigen::Matrix<double, 12, 4>::Zero();
  t(0, 0) = t(4, 0) = t(8, 0) = 1.0;
  t.block<3, 3>(9, 1).setIdentity();
  const Eigen::Matrix4d n = t.transpose() * f.normal * t;
  const Eigen::Vector4d r = t.transpose() * f.rhs;
  const Eigen::LDLT<Eigen::Matrix4d> ldlt(n);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.rcond() > 1e-12)) return e;
  const Eigen::Vector4d x = ldlt.solve(r);
  const double rss = std::max(0.0, f.dv_sq - 2.0 * x.dot(r) + x.dot(n * x));
  const double sigma2 = rss / std::max(1.0, f.rows - 4.0);
  const double inv00 = ldlt.solve(Eigen::Vector4d::Unit(0))(0);
  e.valid = true;
  e.s = x(0);
  e.se = std::sqrt(sigma2 * std::max(0.0, inv00));
  e.decided = f.turned >= cfg.scale_turn_rad && e.se < cfg.scale_se * std::fabs(e.s);
  return e;
}

// The full R and c, with the largest standard error of R's entries.
sensor_monitor::axes_estimate sensor_monitor::solve_axes(const rotation_fit& f, const monitor_settings& cfg) {
  axes_estimate e;
  if (f.rows < 60) return e;
  const Eigen::LDLT<mat12> ldlt(f.normal);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || !(ldlt.rcond() > 1e-12)) return e;
  const vec12 x = ldlt.solve(f.rhs);
  const double rss = std::max(0.0, f.dv_sq - 2.0 * x.dot(f.rhs) + x.dot(f.normal * x));
  const double sigma2 = rss / std::max(1.0, f.rows - 12.0);
  const mat12 inverse = ldlt.solve(mat12::Identity());
  for (int k = 0; k < 9; ++k) e.max_se = std::max(e.max_se, std::sqrt(sigma2 * std::max(0.0, inverse(k, k))));
  e.r = Eigen::Map<const mat3>(x.data());  // column-major, as vec(R)
  e.valid = true;
  const double scale = std::cbrt(std::fabs(e.r.determinant()));
  e.decided = f.turned >= cfg.axes_turn_rad && scale > 0 && e.max_se < cfg.axes_se * scale;
  return e;
}

// The accelerometer's fit is the reference (the gyro has to agree with it); both are pooled when
// they agree, the magnetometer's alone serves when the accelerometer's is undecided.
sensor_monitor::scale_estimate sensor_monitor::chosen_scale(const char** from) const {
  const scale_estimate a = solve_scale(accel_fit_, settings_), m = solve_scale(mag_fit_, settings_);
  *from = "accelerometer";
  if (a.decided && m.decided) {
    if (std::fabs(a.s - m.s) <= settings_.unit_tolerance * std::max(std::fabs(a.s), std::fabs(m.s))) {
      const scale_estimate both = solve_scale(pooled(accel_fit_, mag_fit_), settings_);
      if (both.decided) {
        *from = "accelerometer and magnetometer";
        return both;
      }
    }
    return a;
  }
  if (!a.decided && m.decided) {
    *from = "magnetometer";
    return m;
  }
  return a;
}

sensor_monitor::axes_estimate sensor_monitor::chosen_axes(const char** from) const {
  const axes_estimate a = solve_axes(accel_fit_, settings_), m = solve_axes(mag_fit_, settings_);
  *from = "accelerometer";
  if (a.decided && m.decided) {
    const double scale = std::cbrt(std::fabs(a.r.determinant()));
    if ((a.r - m.r).norm() <= settings_.axes_match * scale) {
      const axes_estimate both = solve_axes(pooled(accel_fit_, mag_fit_), settings_);
      if (both.decided) {
        *from = "accelerometer and magnetometer";
        return both;
      }
    }
    return a;
  }
  if (!a.decided && m.decided) {
    *from = "magnetometer";
    return m;
  }
  return a;
}

// ---- the checks ----

json sensor_monitor::check_samples(double host_now) const {
  if (samples_ == 0)
    return check("samples", "fail", "no samples yet",
                 "check the sensor stage's connection and wire format: GET /api/pipeline shows what "
                 "arrives and what is dropped");
  const double stale = host_now - last_host_t_;
  if (stale > settings_.stale_after_s)
    return check("samples", "fail", fmt::format("stream stale: no sample for {:.1f} s", stale),
                 "check that the sensor is powered, connected and sending");
  return check("samples", "ok", fmt::format("{} samples over {:.1f} s", samples_, seconds_));
}

json sensor_monitor::check_rate() const {
  const rates r = measured_rates();
  if (intervals_.total < 20 || seconds_ < min_stream_s || !std::isfinite(r.hz))
    return check("rate", "unknown", "measuring the rate: keep the sensor streaming for 1 s");
  // Sensor time in the wrong unit shows as a rate a thousand (or a million) times the host's.
  if (std::isfinite(r.host_hz)) {
    const double ratio = r.host_hz / r.hz;
    if (near(ratio, 1e3, settings_.unit_tolerance))
      return check(
          "rate", "fail",
          fmt::format("sensor time in milliseconds? {:.3g} Hz by t, {:.1f} Hz received", r.hz, r.host_hz),
          "send t in seconds, or name the column t_ms in the CSV header");
    if (near(ratio, 1e6, settings_.unit_tolerance))
      return check(
          "rate", "fail",
          fmt::format("sensor time in microseconds? {:.3g} Hz by t, {:.1f} Hz received", r.hz, r.host_hz),
          "send t in seconds, or name the column t_us in the CSV header");
  }
  const double cv = jitter(), gaps = gap_fraction();
  const double median_ms = 1e3 * intervals_.median;
  if ((std::isfinite(cv) && cv > settings_.jitter_warn) || gaps > settings_.gap_warn) {
    std::string numbers = fmt::format("rate unstable: {:.1f} Hz, interval jitter {:.2f} (CV)", r.hz, cv);
    if (gaps > 0)
      numbers += fmt::format(", {:.1f} % of intervals are gaps over {:.1f} ms", 100.0 * gaps,
                             settings_.gap_factor * median_ms);
    return check("rate", "warn", std::move(numbers),
                 "make the link steady (Wi-Fi power saving, USB buffering) and sample on the board's "
                 "timer");
  }
  if (r.hz < settings_.min_rate_hz)
    return check(
        "rate", "warn",
        fmt::format("rate low: {:.1f} Hz; gestures need {:.0f} Hz or more", r.hz, settings_.min_rate_hz),
        "raise the board's output data rate (100 Hz is typical)");
  return check("rate", "ok",
               fmt::format("{:.1f} Hz, interval {:.2f} ms (p99 {:.2f} ms), jitter {:.2f}", r.hz, median_ms,
                           1e3 * interval_quantile(0.99), cv));
}

json sensor_monitor::check_accel_units() const {
  if (rest_weight_ < settings_.rest_needed_s)
    return check("accel_units", "unknown", "hold the sensor still for 2 s");
  const double a = rest_accel_ / rest_weight_, tol = settings_.unit_tolerance, g = settings_.gravity;
  if (near(a, g, settings_.accel_ok))
    return check("accel_units", "ok", fmt::format("|a| at rest = {:.2f} m/s^2", a));
  if (near(a, 1.0, tol))
    return check("accel_units", "fail",
                 fmt::format("accelerometer in g, expected m/s^2 (|a| at rest = {:.2f})", a),
                 "multiply by 9.80665, or name the columns ax_g,ay_g,az_g in the CSV header");
  if (near(a, 1000.0, tol))
    return check("accel_units", "fail",
                 fmt::format("accelerometer in mg, expected m/s^2 (|a| at rest = {:.0f})", a),
                 "multiply by 0.00980665, or name the columns ax_mg,ay_mg,az_mg in the CSV header");
  for (const int counts : {16384, 8192, 4096, 2048}) {
    if (near(a, counts, tol))
      return check(
          "accel_units", "fail",
          fmt::format("accelerometer in raw counts? |a| at rest = {:.0f}, like {} counts per g", a, counts),
          fmt::format("multiply by 9.80665 / {} (the part's sensitivity at its range)", counts));
  }
  if (near(a, g, tol))
    return check(
        "accel_units", "warn",
        fmt::format("accelerometer scale off: |a| at rest = {:.2f} m/s^2, expected 9.81", a),
        "calibrate the accelerometer (the fusion stage's calibration.accel_offset and accel_matrix)");
  return check("accel_units", "warn", fmt::format("|a| at rest = {:.4g}, expected 9.81 m/s^2", a),
               "send the accelerometer in m/s^2, or name its unit in the CSV header (ax_g, ax_mg)");
}

json sensor_monitor::check_gyro_units() const {
  const char* from = nullptr;
  scale_estimate e = chosen_scale(&from);
  // Axes mapped otherwise than +-identity make the fit of R = s I meaningless (a swap gives s
  // near 0): the unit is then the size of R, and the axes check names the mapping.
  const char* axes_from = nullptr;
  const axes_estimate axes = chosen_axes(&axes_from);
  bool mapped = false;
  if (axes.decided) {
    const double size = std::cbrt(std::fabs(axes.r.determinant()));
    const mat3 r = axes.r / size;
    if ((r - mat3::Identity()).norm() > settings_.axes_match &&
        (r + mat3::Identity()).norm() > settings_.axes_match) {
      e = {true, true, size, axes.max_se};
      from = axes_from;
      mapped = true;
    }
  }
  if (!e.decided)
    return check("gyro_units", "unknown", "turn the sensor slowly, a quarter turn or more, a few times");
  const double s = e.s, tol = settings_.unit_tolerance;
  if (near(s, 1.0, tol)) {
    const std::string fitted =
        mapped ? fmt::format("scale {:.2f} against the {}; its axes: see the axes check", s, from)
               : fmt::format("scale {:.3f} +- {:.3f} against the {}", s, e.se, from);
    if (rest_weight_ < settings_.rest_needed_s)
      return check("gyro_units", "ok", fmt::format("gyro in rad/s ({}); bias not measured yet", fitted));
    const double bias = std::fabs(s) * (rest_gyro_ / rest_weight_).norm();
    if (bias > settings_.gyro_bias_warn)
      return check("gyro_units", "warn",
                   fmt::format("gyro in rad/s, but it reads {:.3f} rad/s at rest (bias)", bias),
                   "calibrate the gyro bias: keep the sensor still at start-up, or set the fusion "
                   "stage's calibration.gyro_offset");
    return check("gyro_units", "ok", fmt::format("gyro in rad/s ({}), bias {:.3f} rad/s", fitted, bias));
  }
  if (near(s, rad_per_deg, tol))
    return check("gyro_units", "fail", fmt::format("gyro in deg/s? values 57x too large (scale {:.4f})", s),
                 "convert to rad/s (multiply by 0.0174533), or name the columns gx_dps,gy_dps,gz_dps in "
                 "the CSV header");
  if (near(s, deg_per_rad, tol))
    return check("gyro_units", "fail",
                 fmt::format("gyro values 57x too small: rad/s converted as if deg/s (scale {:.1f})", s),
                 "send rad/s as they are, or drop the _dps suffix from the gyro's column names");
  if (near(s, -1.0, tol))
    return check("gyro_units", "fail", fmt::format("gyro sign inverted (scale {:.2f})", s),
                 "negate the three gyro axes");
  if (near(s, -rad_per_deg, tol))
    return check("gyro_units", "fail", fmt::format("gyro in deg/s and inverted (scale {:.4f})", s),
                 "multiply the gyro by -0.0174533");
  for (const double counts : {131.0, 65.5, 32.8, 16.4}) {
    if (near(s, rad_per_deg / counts, tol))
      return check("gyro_units", "fail",
                   fmt::format("gyro in raw counts? like {} counts per deg/s (scale {:.3g})", counts, s),
                   fmt::format("multiply by 0.0174533 / {} (the part's sensitivity at its range)", counts));
  }
  return check("gyro_units", "warn", fmt::format("gyro scale {:.3g}, expected 1 (rad/s)", s),
               "check the gyro's unit and its range setting");
}

json sensor_monitor::check_axes() const {
  const char* from = nullptr;
  const axes_estimate e = chosen_axes(&from);
  if (!e.decided)
    return check("axes", "unknown", "turn the sensor slowly about each of its three axes in turn");
  const double det = e.r.determinant();
  const mat3 r = e.r / std::cbrt(std::fabs(det));
  mat3 p;
  const bool permutation = nearest_signed_permutation(r, p) && (r - p).norm() < settings_.axes_match;
  const int flipped = permutation && p.isDiagonal() ? int((p.diagonal().array() < 0).count()) : -1;
  if (det < 0) {
    if (flipped == 3)
      return check("axes", "fail", fmt::format("all three gyro axes inverted (det R = {:.3f})", det),
                   "negate the three gyro axes");
    if (flipped == 1) {
      int i = 0;
      p.diagonal().minCoeff(&i);
      return check("axes", "fail",
                   fmt::format("axes left-handed: gyro {} is inverted relative to the other axes (det R = "
                               "{:.3f})",
                               axis_name(i), det),
                   fmt::format("negate g{}: send the gyro as {}", axis_name(i), remapped(p, 'g')));
    }
    if (permutation) {
      // Two axes swapped (a transposition, perhaps with a sign) or a mirrored cycle.
      std::string swapped;
      int moved = 0;
      for (int i = 0; i < 3; ++i) {
        if (p(i, i) != 0) continue;
        swapped += moved++ ? std::string(" and ") + axis_name(i) : axis_name(i);
      }
      const std::string what = moved == 2 ? fmt::format("gyro {} swapped", swapped)
                                          : fmt::format("gyro axes permuted to {}", remapped(p, 'g'));
      return check(
          "axes", "fail",
          fmt::format("axes left-handed: {} against the accelerometer's (det R = {:.3f})", what, det),
          fmt::format("send the gyro as {}", remapped(p, 'g')));
    }
    return check("axes", "fail",
                 fmt::format("axes left-handed (det R = {:.3f}): one axis of the gyro (or of the "
                             "accelerometer) is inverted relative to the others",
                             det),
                 "check the sign of each gyro axis against the accelerometer's");
  }
  if (permutation && p.isIdentity())
    return check(
        "axes", "ok",
        fmt::format("gyro and accelerometer axes agree (R within {:.3f} of identity, against the {})",
                    (r - p).cwiseAbs().maxCoeff(), from));
  if (flipped == 2) {
    int i = 0;
    p.diagonal().maxCoeff(&i);
    std::string pair;
    for (int j = 0; j < 3; ++j)
      if (j != i) pair += pair.empty() ? axis_name(j) : std::string(" and ") + axis_name(j);
    return check("axes", "warn",
                 fmt::format("gyro {} inverted against the accelerometer's (or the accelerometer's {} is)",
                             pair, axis_name(i)),
                 fmt::format("negate a{} (or send the gyro as {})", axis_name(i), remapped(p, 'g')));
  }
  if (permutation)
    return check(
        "axes", "warn",
        fmt::format("gyro axes swapped against the accelerometer's: the true rate is {}", remapped(p, 'g')),
        fmt::format("send the gyro as {}", remapped(p, 'g')));
  return check(
      "axes", "warn",
      fmt::format("gyro and accelerometer axes not aligned (det R = {:.3f}, no axis permutation fits)", det),
      "mount the sensors in one frame, or calibrate their alignment");
}

json sensor_monitor::check_mag() const {
  if (samples_ == 0) return check("mag", "unknown", "no samples yet");
  if (mag_absent()) {
    const char* why = mag_last_fault_ == mag_fault::zero       ? " (all zero)"
                      : mag_last_fault_ == mag_fault::constant ? " (constant)"
                                                               : "";
    return check("mag", "warn",
                 fmt::format("magnetometer absent{}: heading will drift; fusion uses gyro and accelerometer "
                             "only",
                             why),
                 "connect the magnetometer, or set the fusion stage's use_mag to false");
  }
  if (!mag_ever_valid_ || mag_valid_s_ < min_stream_s)
    return check("mag", "unknown", "collecting magnetometer samples: keep streaming for 1 s");
  const double m = mag_mean_;
  const double lo = std::min(mag_min_[0], mag_bucket_used_[1] ? mag_min_[1] : mag_min_[0]);
  const double hi = std::max(mag_max_[0], mag_bucket_used_[1] ? mag_max_[1] : mag_max_[0]);
  const double spread = (hi - lo) / m;
  const char* calibrate = "run the magnetometer calibration, away from metal and magnets";
  if (m >= settings_.mag_min_ut && m <= settings_.mag_max_ut) {
    if (spread > settings_.mag_spread_warn)
      return check("mag", "warn",
                   fmt::format("field distorted or not calibrated: |m| from {:.1f} to {:.1f} uT", lo, hi),
                   calibrate);
    // The magnetometer's own axes against the accelerometer's: its fit R_m = K R_a, where K maps
    // accelerometer-frame vectors into the magnetometer's frame.
    const axes_estimate ra = solve_axes(accel_fit_, settings_), rm = solve_axes(mag_fit_, settings_);
    if (ra.decided && rm.decided) {
      mat3 k = rm.r * ra.r.inverse();
      k /= std::cbrt(std::fabs(k.determinant()));
      mat3 p;
      if ((k - mat3::Identity()).norm() > settings_.axes_match) {
        if (nearest_signed_permutation(k, p) && (k - p).norm() < settings_.axes_match) {
          // Sent as K^T m (= K^-1 m), the field reads in the accelerometer's frame.
          return check(
              "mag", "fail",
              fmt::format("magnetometer axes differ from the accelerometer's: in its frame the field "
                          "reads {}",
                          remapped(p.transpose(), 'm')),
              fmt::format("send the magnetometer as {}", remapped(p.transpose(), 'm')));
        }
        return check("mag", "warn", "magnetometer axes not aligned with the accelerometer's",
                     "mount the sensors in one frame, or calibrate their alignment");
      }
    }
    return check("mag", "ok", fmt::format("|m| = {:.1f} uT ({:.1f}..{:.1f})", m, lo, hi));
  }
  if (m >= 0.01 * settings_.mag_min_ut && m <= 0.01 * settings_.mag_max_ut)
    return check("mag", "fail", fmt::format("magnetometer in gauss? expected uT (|m| = {:.3f})", m),
                 "multiply by 100, or name the columns mx_gauss,my_gauss,mz_gauss in the CSV header");
  if (m >= 10.0 * settings_.mag_min_ut && m <= 10.0 * settings_.mag_max_ut)
    return check("mag", "fail", fmt::format("magnetometer in milligauss? expected uT (|m| = {:.0f})", m),
                 "multiply by 0.1, or name the columns mx_mgauss,my_mgauss,mz_mgauss in the CSV header");
  if (m >= 1000.0 * settings_.mag_min_ut && m <= 1000.0 * settings_.mag_max_ut)
    return check("mag", "fail", fmt::format("magnetometer in nT? expected uT (|m| = {:.0f})", m),
                 "multiply by 0.001, or name the columns mx_nt,my_nt,mz_nt in the CSV header");
  if (m > settings_.mag_distorted_ut)
    return check("mag", "warn",
                 fmt::format("field distorted or not calibrated: |m| = {:.0f} uT, expected 25..65", m),
                 calibrate);
  return check("mag", "warn",
               fmt::format("field distorted or not calibrated: |m| = {:.1f} uT, expected 25..65", m),
               calibrate);
}

json sensor_monitor::check_temperature() const {
  if (!temperature_seen_ || temperature_missing_s_ > mag_missing_after_s)
    return check("temperature", "unknown", "the sensor reports no temperature (optional)");
  return check("temperature", "ok", fmt::format("{:.1f} degC", temperature_));
}

json sensor_monitor::report(double host_now) const {
  const rates r = measured_rates();
  const interval_stats& h = intervals_;
  const bool any = samples_ > 0 && has_prev_;
  const double max_interval = std::max(h.max_now, h.max_before);
  const bool resting = still_s_ >= settings_.rest_settle_s;
  const bool rest_known = rest_weight_ >= settings_.rest_needed_s;

  json mag = nullptr;
  if (mag_ever_valid_ && !mag_absent()) {
    const double lo = std::min(mag_min_[0], mag_bucket_used_[1] ? mag_min_[1] : mag_min_[0]);
    const double hi = std::max(mag_max_[0], mag_bucket_used_[1] ? mag_max_[1] : mag_max_[0]);
    mag = {{"now", last_mag_.norm()}, {"mean", mag_mean_}, {"min", lo}, {"max", hi}};
  }
  const char* scale_from = nullptr;
  const char* axes_from = nullptr;
  const scale_estimate scale = chosen_scale(&scale_from);
  const axes_estimate axes = chosen_axes(&axes_from);
  json axes_rows = nullptr;
  if (axes.valid) {
    axes_rows = json::array();
    for (int i = 0; i < 3; ++i) axes_rows.push_back({axes.r(i, 0), axes.r(i, 1), axes.r(i, 2)});
  }

  json out = {{"samples", samples_},
              {"seconds", seconds_},
              {"rate",
               {{"hz", number(r.hz)},
                {"host_hz", number(r.host_hz)},
                {"interval_ms",
                 {{"mean", number(h.n > 0 ? 1e3 * h.sum / h.n : nan)},
                  {"p50", number(1e3 * interval_quantile(0.5))},
                  {"p99", number(1e3 * interval_quantile(0.99))},
                  {"max", number(h.total > 0 ? 1e3 * max_interval : nan)}}},
                {"jitter", number(jitter())},
                {"gaps", h.gaps},
                {"stale_s", number(any ? host_now - last_host_t_ : nan)}}},
              {"norms",
               {{"accel_ms2",
                 {{"now", number(any ? last_accel_.norm() : nan)},
                  {"mean", number(any ? accel_mean_ : nan)},
                  {"at_rest", number(rest_known ? rest_accel_ / rest_weight_ : nan)}}},
                {"gyro_rads",
                 {{"now", number(any ? last_gyro_.norm() : nan)},
                  {"mean", number(any ? gyro_mean_ : nan)},
                  {"at_rest", number(rest_known ? (rest_gyro_ / rest_weight_).norm() : nan)}}},
                {"mag_ut", mag}}},
              {"at_rest", resting},
              {"rest_s", still_s_},
              {"fit",
               {{"gyro_scale", number(scale.valid ? scale.s : nan)},
                {"gyro_scale_se", number(scale.valid ? scale.se : nan)},
                {"gyro_scale_from", scale.decided ? json(scale_from) : json(nullptr)},
                {"axes", axes_rows},
                {"axes_det", number(axes.valid ? axes.r.determinant() : nan)},
                {"axes_from", axes.decided ? json(axes_from) : json(nullptr)}}},
              {"checks", json::array({check_samples(host_now), check_rate(), check_accel_units(),
                                      check_gyro_units(), check_axes(), check_mag(), check_temperature()})}};
  return out;
}

}  // namespace marionette::sensor_check
