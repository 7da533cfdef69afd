// Gyro offset calibration: the mean of the raw gyro over a few seconds of continuous stillness
// (the fusion's rest detector decides what is still; any motion restarts the count), with the
// mean temperature, so that the offset can be referred to it, and the noise. Fed raw samples one
// by one by the live procedure. Not thread-safe: one per procedure.
#pragma once

#include <marionette/plugin.h>

#include <cstddef>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "calibration_state.hpp"
#include "quaternion.hpp"
#include "raw_rest_tracker.hpp"

namespace marionette::fusion {

struct gyro_bias_calibration_settings {
  double seconds = 3.0;   // s of continuous rest to average (after rest is declared)
  double timeout = 30.0;  // s without that much rest before the procedure fails; 0 = never
  robust_settings rest = raw_rest_settings();
};

struct gyro_bias_result {
  bool ok = false;
  std::string reason;                                               // why it failed, "" when ok
  vec3 offset{};                                                    // rad/s, the mean raw gyro at rest
  double temperature_c = std::numeric_limits<double>::quiet_NaN();  // mean, NaN when not reported
  vec3 noise_sd{};       // rad/s, standard deviation of each axis at rest
  double seconds = 0.0;  // s averaged
  std::size_t samples = 0;
  int restarts = 0;  // times motion restarted the count

  // {"ok", "reason", "calibration": {"gyro_offset" (rad/s), "gyro_temperature_ref_c" (only with a
  // temperature)} (only when ok), "quality": {"noise_sd" (rad/s), "temperature_c" (or null),
  // "seconds", "samples", "restarts"}}.
  nlohmann::json to_json() const;
};

class gyro_bias_calibration {
 public:
  explicit gyro_bias_calibration(const gyro_bias_calibration_settings& settings = {});

  // One raw sample (SI units; temperature read when MAR_IMU_HAS_TEMPERATURE is set). Once done or
  // failed, further samples are ignored.
  calibration_state add(const mar_imu_sample& s);
  calibration_state state() const { return state_; }
  // Collected fraction of the still time, 0..1.
  double progress() const;
  const std::string& reason() const { return result_.reason; }
  // The result so far; final once the state is done or failed.
  const gyro_bias_result& result() const { return result_; }
  void reset();

 private:
  void restart();
  void finish();

  gyro_bias_calibration_settings settings_;
  raw_rest_tracker rest_;
  calibration_state state_ = calibration_state::waiting_for_rest;
  gyro_bias_result result_;
  double elapsed_ = 0.0, collected_ = 0.0;
  double longest_ = 0.0;  // the longest stillness seen, rest declared or not (for the failure)
  // Sums relative to the first sample of the stretch (keeps the variance exact in doubles).
  vec3 first_{}, sum_{}, sum_sq_{};
  double temperature_sum_ = 0.0;
  std::size_t n_ = 0, temperature_n_ = 0;
};

}  // namespace marionette::fusion
