// Rest detection on raw samples, for the calibration procedures: the fusion's rest_detector fed
// from mar_imu_sample times, its filters following the measured sample rate. A gap in the times
// (or time going back) restarts the detection. Not thread-safe: one per procedure.
#pragma once

#include <marionette/plugin.h>

#include "lowpass.hpp"
#include "rest_detector.hpp"
#include "robust_settings.hpp"

namespace marionette::fusion {

// The fusion's rest thresholds, with a bias clip wide enough for an uncalibrated gyro (consumer
// parts are specified to a few deg/s of zero-rate offset; the fusion's 2 deg/s would never see
// such a part at rest).
robust_settings raw_rest_settings();

class raw_rest_tracker {
 public:
  // Samples further apart than this (s) are not one still stretch.
  static constexpr double max_gap = 0.5;

  explicit raw_rest_tracker(const robust_settings& settings = raw_rest_settings());
  raw_rest_tracker(const raw_rest_tracker&) = delete;
  raw_rest_tracker& operator=(const raw_rest_tracker&) = delete;

  // Feeds one raw sample; returns its time step (s), 0 for the first one and after a restart.
  double update(const mar_imu_sample& s);
  bool at_rest() const { return detector_.at_rest(); }
  // Time the sensor has been still (s), counted from before rest is declared.
  double still_time() const { return detector_.rest_time(); }
  void reset();

 private:
  robust_settings settings_;
  rest_detector detector_{settings_};
  sample_period_tracker period_;
  double last_t_ = 0.0;
  bool have_t_ = false;
};

}  // namespace marionette::fusion
