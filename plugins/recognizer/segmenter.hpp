// Gesture segmentation (paper 4.1 and 4.2): finds where gestures start and end in the live
// stream, from the magnitudes of gravity-free acceleration (eq 13) and angular rate (eq 14), or
// from the gesture button (press starts, release ends).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "motion_frame.hpp"

namespace marionette::recognizer {

struct segmentation_settings {
  // "auto": thresholds only; "button": the gesture button only; "both" (default): thresholds,
  // and a button press takes over until its release.
  std::string mode = "both";
  // The paper's thresholds. Lower ones gain a little on android-digits but sit at a hand-held
  // phone's tremor and accelerometer scale error (docs/recognizer.md).
  double accel_threshold = 0.2 * standard_gravity;  // m/s^2 on AccelMag (eq 13), default 0.2 g
  double gyro_threshold = 0.3490658503988659;       // rad/s on GyroMag (eq 14), default 20 deg/s
  // Temporal threshold: motion that resumes within this time belongs to the same gesture, s.
  double merge_gap = 0.3;
  // A pause at least this long inside a gesture separates two sub-segments, s.
  double min_pause = 0.1;
  double min_duration = 0.15;  // shorter candidates are dropped, s
  double max_duration = 10.0;  // a gesture is cut after this long, s
  // Gyro-based detection validates acceleration-based segments: the angular rate must be above
  // its threshold for at least this long inside a segment (ignored when there is no gyro), s.
  bool validate_with_gyro = true;
  double min_gyro_time = 0.04;
  // Each threshold-detected gesture is extended on both sides by padding_fraction of its
  // duration, at most `padding` seconds (and after the end at most merge_gap; bounded by the
  // data): the thresholds cut a stroke's soft start and end, whose length scales with the stroke.
  // 0.3 s by default (0: the thresholds' cut as it is; docs/recognizer.md).
  double padding = 0.3;
  double padding_fraction = 0.15;
};

// The padding added before and after a threshold-detected stroke of this duration, s.
double stroke_padding(const segmentation_settings& s, double stroke_duration);
double stroke_trailing_padding(const segmentation_settings& s, double stroke_duration);

// What the segmenter reports after a sample.
struct segment_event {
  enum kind_t { none, started, ended } kind = none;
  double start_t = 0.0;  // first moving sample (button: the press)
  double end_t = 0.0;    // last moving sample (button: the release)
  unsigned sub_segments = 0;
  bool by_button = false;
};

// AccelMag (eq 13) of a frame: |gravity-free acceleration|; NaN when the frame has none (no
// fusion: the segmenter then uses the raw accelerometer, below). GyroMag (eq 14): |gyro|.
double accel_magnitude(const motion_frame& f);
double gyro_magnitude(const motion_frame& f);

// AccelMag without fusion and without a gyroscope: the accelerometer's distance from its own slow
// mean, which stands for gravity. ||accel| - g| (used when a gyroscope sees the turns) is blind
// to a turn, since the magnitude of gravity does not change when the hand turns, and reads a
// scale error as motion; this sees both turns and pushes. A mean with
// time constant tau lags a turn at rate w by about g w tau, so tau = accel_threshold / (g x
// gyro_threshold) sees a turn as moving from the rate where a gyroscope would. Not thread-safe.
class raw_accel_magnitude {
 public:
  explicit raw_accel_magnitude(const segmentation_settings& s);
  double push(double t, const vec3& accel);
  void reset() { seen_ = false; }

 private:
  double time_constant_;
  bool seen_ = false;
  double last_t_ = 0.0;
  vec3 mean_{};
};

// The online segmenter: one push per sample, in time order. Not thread-safe.
class segmenter {
 public:
  explicit segmenter(segmentation_settings settings = {});
  segment_event push(const motion_frame& f);
  // Ends a gesture in progress now (end of a recording, or a REST-delimited stop).
  segment_event flush();
  bool in_gesture() const { return started_; }
  bool candidate() const { return active_; }
  double candidate_start() const { return start_t_; }
  unsigned sub_segments() const { return sub_segments_; }
  const segmentation_settings& settings() const { return settings_; }

 private:
  segment_event finish(double end_t);
  void reset();

  segmentation_settings settings_;
  raw_accel_magnitude raw_accel_;
  bool active_ = false, started_ = false, button_ = false;
  double start_t_ = 0.0, last_active_t_ = 0.0, last_t_ = 0.0, gyro_time_ = 0.0;
  bool has_gyro_ = false;
  bool moving_ = false, seen_ = false;
  unsigned sub_segments_ = 0;
};

// Offline: all segments of a recording (the online segmenter run over it, then flushed).
std::vector<segment_event> find_segments(std::span<const motion_frame> frames,
                                         const segmentation_settings& s);

}  // namespace marionette::recognizer
