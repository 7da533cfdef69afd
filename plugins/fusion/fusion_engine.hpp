// One fusion pipeline for one sensor: preprocessing, the chosen filter (paper or robust), gravity
// removal and Euler angles, turning each mar_imu_sample into a full mar_motion_sample. The stage
// and the eval both run this class, so they run the same code. Not thread-safe: one per stage.
#pragma once

#include <marionette/plugin.h>

#include <memory>

#include "fusion_params.hpp"
#include "paper_filter.hpp"
#include "preprocessing.hpp"
#include "rest_detector.hpp"
#include "robust_filter.hpp"

namespace marionette::fusion {

class fusion_engine {
 public:
  explicit fusion_engine(const fusion_settings& settings);

  // Processes one raw sample into out (every field filled).
  void process(const mar_imu_sample& in, mar_motion_sample& out);
  // Sensor -> ENU orientation after the last sample.
  quat orientation() const;
  // The gyro bias estimate, rad/s (paper mode: -K_i J, what the integral term removes).
  vec3 gyro_bias() const;
  double gyro_bias_sigma() const;
  void restore_gyro_bias(const vec3& bias, double sigma);
  const fusion_settings& settings() const { return settings_; }
  // The robust filter, or nullptr in paper mode.
  const robust_filter* robust() const { return robust_.get(); }
  const paper_filter* paper() const { return paper_.get(); }
  uint64_t samples() const { return samples_; }
  // Starts again from the next sample. The gyro bias estimate belongs to the sensor and is kept,
  // unless the next stream may come from another one.
  void reset(bool keep_gyro_bias = true);
  // Calibration and low-pass settings from the next sample on (a calibration just measured); the
  // orientation and the filter's state are kept.
  void set_preprocess(const preprocess_settings& p) {
    settings_.preprocess = p;
    preprocess_ = preprocessor(p);
  }
  // The next sample starts a new timeline (its time is earlier than the last one's): it is
  // fused with no time step, the orientation kept.
  void restart_clock() { have_t_ = false; }

 private:
  fusion_settings settings_;
  preprocessor preprocess_;
  std::unique_ptr<robust_filter> robust_;
  std::unique_ptr<paper_filter> paper_;
  std::unique_ptr<rest_detector> paper_rest_;  // rest flag in paper mode
  sample_period_tracker paper_period_;         // its coefficients follow the sample rate
  double last_t_ = 0.0;
  bool have_t_ = false;
  uint64_t samples_ = 0;
};

}  // namespace marionette::fusion
