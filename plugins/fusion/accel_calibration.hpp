// Six-pose accelerometer calibration: the sensor is held still with each axis up and then down;
// each still pose is averaged and classified by its dominant axis and sign. From the six means,
// a per-axis offset and scale (a diagonal matrix) such that a = M (raw - offset) has |a| = g in
// every pose (six equations, six unknowns, solved by Gauss-Newton from the axis-pair estimate, so
// that poses held a few degrees off the axes do not bias it). Not thread-safe: one per procedure.
#pragma once

#include <marionette/plugin.h>

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "calibration_state.hpp"
#include "preprocessing.hpp"
#include "raw_rest_tracker.hpp"

namespace marionette::fusion {

struct accel_calibration_settings {
  double gravity = 9.80665;    // m/s^2, standard gravity
  double pose_seconds = 1.0;   // s of rest (after rest is declared) that make a pose
  double max_tilt_deg = 20.0;  // a pose's mean must be this close to an axis to count
  double timeout = 180.0;      // s before the procedure fails without all six; 0 = never
  double max_residual = 0.01;  // largest relative error of |a| over the poses after the fit
  robust_settings rest = raw_rest_settings();
};

// A pose: which axis points up, 0..5 for +x, -x, +y, -y, +z, -z ("+x": the x axis up, reading +g).
inline constexpr std::array<const char*, 6> accel_pose_names{"+x", "-x", "+y", "-y", "+z", "-z"};

struct accel_pose {
  bool captured = false;
  vec3 mean{};  // m/s^2, mean raw reading
  double seconds = 0.0;
  std::size_t samples = 0;
};

struct accel_calibration_result {
  bool ok = false;
  std::string reason;
  vec3 offset{};               // m/s^2
  matrix3 matrix = identity3;  // diagonal: the per-axis scale
  double residual = 0.0;       // max over the poses of | |M (mean - offset)| - g | / g
  double gravity = 9.80665;    // g, m/s^2
  std::array<accel_pose, 6> poses;
  std::vector<std::string> missing;  // names of the poses not captured

  // {"ok", "reason", "calibration": {"accel_offset" (m/s^2), "accel_matrix" (3 rows)} (only when
  // ok), "quality": {"residual", "gravity", "missing": [names], "poses": {name: {"mean",
  // "seconds", "samples"}}}}.
  nlohmann::json to_json() const;
};

// The offset and scale from six pose means, indexed as accel_pose_names. Fails (ok false) when
// the system is singular or the fit does not converge.
accel_calibration_result fit_six_poses(const std::array<vec3, 6>& means, double gravity = 9.80665);

class accel_calibration {
 public:
  explicit accel_calibration(const accel_calibration_settings& settings = {});

  // One raw sample. The state is collecting while a still pose is being averaged, waiting_for_rest
  // between poses; done as soon as all six are held (a pose held again replaces the earlier one).
  calibration_state add(const mar_imu_sample& s);
  calibration_state state() const { return state_; }
  // Poses captured, 0..1.
  double progress() const;
  // The pose being held (index into accel_pose_names), -1 when moving or not along an axis.
  int current_pose() const { return current_; }
  // Still poses rejected for being too far from every axis.
  int unaligned() const { return unaligned_; }
  std::vector<std::string> missing() const;
  // Fits with what was captured; fails naming the missing poses.
  const accel_calibration_result& finish();
  const accel_calibration_result& result() const { return result_; }
  const std::string& reason() const { return result_.reason; }
  void reset();

 private:
  void end_stretch();
  int classify(const vec3& mean) const;

  accel_calibration_settings settings_;
  raw_rest_tracker rest_;
  calibration_state state_ = calibration_state::waiting_for_rest;
  std::array<accel_pose, 6> poses_;
  accel_calibration_result result_;
  double elapsed_ = 0.0;
  // The current still stretch.
  vec3 sum_{};
  std::size_t n_ = 0;
  double stretch_ = 0.0;
  int current_ = -1;
  bool counted_unaligned_ = false;
  int unaligned_ = 0;
};

}  // namespace marionette::fusion
