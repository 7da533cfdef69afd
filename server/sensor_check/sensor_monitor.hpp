// Watches a sensor stage's raw samples and tells the user, in plain words, whether the board is
// set up right: the stream's rate and gaps, the units of each sensor, the handedness of the gyro's
// axes against the accelerometer's, and whether a magnetometer is there and calibrated.
#pragma once

#include <marionette/plugin.h>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <cstddef>
#include <cstdint>

namespace marionette::sensor_check {

// Thresholds of the checks. Defaults suit hand-held consumer MEMS boards at 25..1000 Hz.
struct monitor_settings {
  double stale_after_s = 2.0;    // `samples` fails when no sample arrived for this long (host time)
  double rate_window_s = 4.0;    // `rate.hz` is measured over about this much sensor time
  double min_rate_hz = 25.0;     // slower streams warn: gestures need more samples than that
  double gap_factor = 2.5;       // an interval longer than gap_factor x the median is a gap
  double jitter_warn = 0.25;     // coefficient of variation of the intervals above which `rate` warns
  double gap_warn = 0.02;        // fraction of recent intervals that are gaps above which `rate` warns
  double unit_tolerance = 0.15;  // a ratio within 15 % of a known unit's factor names that unit

  // Stillness: each sensor stays within a fraction of its own low-passed value.
  double still_accel = 0.015;     // RMS deviation / |a|
  double still_mag = 0.05;        // RMS deviation / |m|
  double still_gyro_rads = 0.05;  // RMS deviation, rad/s; 0.5 in raw units until the unit is known
  double rest_settle_s = 0.3;     // still for this long before it counts as rest
  double rest_needed_s = 1.0;     // rest time the at-rest checks need

  double gravity = 9.80665;      // m/s^2
  double accel_ok = 0.05;        // |a| at rest within 5 % of gravity is ok
  double gyro_bias_warn = 0.05;  // rad/s: a larger gyro mean at rest warns

  // Rotation fits of dv ~ -(R omega) x v dt over windows of fit_window_s, forgotten over
  // fit_memory_s of motion. An accelerometer window counts only while |a| stays within near_g of
  // gravity (slow motion, little linear acceleration), a magnetometer window while |m| stays
  // within near_field of its mean.
  double fit_window_s = 0.1;
  double fit_memory_s = 30.0;
  double near_g = 0.05;
  double near_field = 0.15;
  double scale_se = 0.05;       // the gyro scale is decided when its standard error is below 5 %
  double scale_turn_rad = 1.5;  // ... and the reference vectors turned at least this much
  double axes_se = 0.08;        // R is decided when every entry's standard error is below this
  double axes_turn_rad = 3.0;   // ... and the vectors turned at least this much
  double axes_match = 0.35;     // R within this (Frobenius) of a signed permutation is that one

  double mag_min_ut = 25.0, mag_max_ut = 65.0;  // the earth's field anywhere
  double mag_distorted_ut = 100.0;              // above this, something near distorts it
  double mag_spread_warn = 0.3;                 // (max - min) / mean of |m| above this warns
  double mag_constant_s = 2.0;                  // a field unchanged this long is a placeholder
};

// Not thread-safe: one owner thread calls add() (the pipeline thread, once per raw sample),
// report() and reset(); whoever serves the report elsewhere takes a copy under its own lock.
// add() is O(1) and never allocates. All state is fixed-size and inside the object
// (footprint_bytes()): recent statistics are windows or exponentially forgotten sums, so memory
// stays bounded however long the stream runs.
class sensor_monitor {
 public:
  // The histogram of intervals: log-spaced bins from 10 us to about 150 s, 3 % wide; a quantile
  // is the mean of the intervals in its bin (exact for a clocked stream's few distinct values).
  static constexpr std::size_t interval_bins = 560;
  // Rate checkpoints, one every rate_window_s / (rate_checkpoints - 1) of sensor time.
  static constexpr std::size_t rate_checkpoints = 17;

  explicit sensor_monitor(const monitor_settings& settings = {});

  // [pipeline-thread] One raw sample of the sensor stage. A sample flagged
  // MAR_IMU_DISCONTINUITY (or earlier than the one before) starts a new stream: no interval is
  // measured across it, statistics carry on.
  void add(const mar_imu_sample& sample);

  // The report, a JSON object:
  //   samples, seconds (sensor time covered),
  //   rate {hz (sensor t, last rate_window_s), host_hz (host_t), interval_ms {mean, p50, p99, max},
  //         jitter (CV of the intervals that are not gaps), gaps (count), stale_s},
  //   norms {accel_ms2 {now, mean, at_rest}, gyro_rads {now, mean, at_rest (|mean| = the bias)},
  //          mag_ut {now, mean, min, max} or null}, in the units the sensor sent,
  //   at_rest, rest_s (how long it has been still),
  //   fit {gyro_scale, gyro_scale_se, gyro_scale_from, axes (R, 3 rows), axes_det, axes_from},
  //   checks [{id, status ok|warn|fail|unknown, message, fix (empty when there is nothing to do)}]
  //   for the ids samples, rate, accel_units, gyro_units, axes, mag, temperature, in that order.
  // Numbers not measured yet are null. host_now: the host's monotonic clock, s (that of
  // mar_imu_sample::host_t).
  nlohmann::json report(double host_now) const;

  // Forget every sample, as if just constructed with the same settings.
  void reset();

  uint64_t samples() const { return samples_; }
  // Every byte the monitor will ever use: it holds no heap memory.
  static constexpr std::size_t footprint_bytes();

 private:
  using vec3 = Eigen::Vector3d;
  using mat3 = Eigen::Matrix3d;
  using mat12 = Eigen::Matrix<double, 12, 12>;
  using vec12 = Eigen::Matrix<double, 12, 1>;

  // Intervals of sensor time: a log histogram halved every `halving` intervals (it holds about
  // the last 2 x halving of them), with exact sums and maxima over the same span.
  struct interval_stats {
    static constexpr uint32_t halving = 1024;
    std::array<double, interval_bins> bins{};
    std::array<double, interval_bins> bin_sums{};  // sum of the intervals in each bin
    double mass = 0;                               // sum of bins
    double n = 0, sum = 0;                         // every interval (the mean)
    double jn = 0, jsum = 0, jsq = 0;              // intervals that are not gaps (the jitter)
    double max_now = 0, max_before = 0;
    double median = 0;  // refreshed every 64 intervals, for the gap test
    uint32_t since_halving = 0;
    uint64_t total = 0, gaps = 0;
  };
  struct checkpoint {
    double t = 0, host_t = 0;
    uint64_t count = 0;
  };
  // Stillness whatever the unit: a fast low-pass (to quiet the noise) against a slow one, and the
  // mean square of their difference.
  struct steadiness {
    vec3 fast = vec3::Zero(), slow = vec3::Zero();
    double deviation = 0;
    bool primed = false;
  };
  // One reference vector v fixed in the world (gravity, the earth's field) seen from the sensor:
  // dv/dt = -omega x v. Over each short window, with u = v / |v(start)|,
  //   dv = v(end) - v(start) = sum dt u x (R omega - c),
  // linear in x = [vec(R) column-major; c] (c = R times the gyro's bias): the normal equations of
  // that least-squares fit are summed here.
  struct rotation_fit {
    bool open = false;
    vec3 v0 = vec3::Zero(), v_prev = vec3::Zero(), w_prev = vec3::Zero();
    double inv_norm = 0, span = 0;
    mat3 q_sum = mat3::Zero();  // sum dt u_mid omega_mid^T
    vec3 u_sum = vec3::Zero();  // sum dt u_mid
    mat12 normal = mat12::Zero();
    vec12 rhs = vec12::Zero();
    double dv_sq = 0, rows = 0, turned = 0;  // sum |dv|^2, residual count, sum |dv| (the turn seen)
  };
  struct scale_estimate {
    bool valid = false, decided = false;
    double s = 0, se = 0;
  };
  struct axes_estimate {
    bool valid = false, decided = false;
    mat3 r = mat3::Zero();
    double max_se = 0;
  };
  enum class mag_fault { none, not_finite, zero, constant };
  struct rates {
    double hz, host_hz;
  };

  void add_interval(double dt);
  void add_checkpoint(const mar_imu_sample& s);
  const vec3* read_mag(const mar_imu_sample& s, double step);
  void update_rest(const vec3& a, const vec3& w, const vec3* m, double step);
  void update_norms(const vec3& a, const vec3& w, const vec3* m, double t, double step);
  void update_fit(rotation_fit& fit, const vec3* v, const vec3& w, double dt, bool continuous);
  void close_window(rotation_fit& fit, const vec3& v);
  void refresh_scale_hint();

  double interval_quantile(double q) const;
  double gap_fraction() const;
  double jitter() const;
  rates measured_rates() const;
  double gravity_reference() const;
  bool mag_absent() const;
  static rotation_fit pooled(const rotation_fit& a, const rotation_fit& b);
  static scale_estimate solve_scale(const rotation_fit& f, const monitor_settings& cfg);
  static axes_estimate solve_axes(const rotation_fit& f, const monitor_settings& cfg);
  scale_estimate chosen_scale(const char** from) const;
  axes_estimate chosen_axes(const char** from) const;

  nlohmann::json check_samples(double host_now) const;
  nlohmann::json check_rate() const;
  nlohmann::json check_accel_units() const;
  nlohmann::json check_gyro_units() const;
  nlohmann::json check_axes() const;
  nlohmann::json check_mag() const;
  nlohmann::json check_temperature() const;

  monitor_settings settings_;

  uint64_t samples_ = 0;
  bool has_prev_ = false;
  double prev_t_ = 0, last_host_t_ = 0, seconds_ = 0;
  vec3 last_accel_ = vec3::Zero(), last_gyro_ = vec3::Zero(), last_mag_ = vec3::Zero();

  interval_stats intervals_;
  std::array<checkpoint, rate_checkpoints> checkpoints_{};
  std::size_t checkpoint_head_ = 0, checkpoint_count_ = 0;

  steadiness accel_still_, gyro_still_, mag_still_;
  double still_s_ = 0;     // how long every sensor has been still, s (0 when moving)
  double scale_hint_ = 0;  // |gyro scale| once decided, 0 before: the gyro's stillness threshold
  double hint_due_t_ = 0;

  // At rest, forgotten over a minute of rest: weight (s), sum dt |a|, sum dt omega.
  double rest_weight_ = 0, rest_accel_ = 0;
  vec3 rest_gyro_ = vec3::Zero();

  // Norms: EW means over about 10 s of sensor time; |m| extremes in two buckets of 10 s.
  bool norms_primed_ = false;
  double accel_mean_ = 0, gyro_mean_ = 0, mag_mean_ = 0;
  std::array<double, 2> mag_min_{}, mag_max_{};
  std::array<bool, 2> mag_bucket_used_{};
  double mag_bucket_start_ = 0;

  // Magnetometer presence.
  bool mag_ever_valid_ = false, mag_previous_set_ = false;
  mag_fault mag_last_fault_ = mag_fault::none;
  double mag_missing_s_ = 0;  // sensor time since the last valid magnetometer sample
  double mag_valid_s_ = 0;    // sensor time covered by valid magnetometer samples
  double mag_unchanged_since_ = 0;
  vec3 mag_previous_raw_ = vec3::Zero();

  bool temperature_seen_ = false;
  double temperature_ = 0, temperature_missing_s_ = 0;

  rotation_fit accel_fit_, mag_fit_;
};

constexpr std::size_t sensor_monitor::footprint_bytes() { return sizeof(sensor_monitor); }

}  // namespace marionette::sensor_check
