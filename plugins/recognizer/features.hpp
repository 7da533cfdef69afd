// Feature extraction: turns the motion frames of one gesture into the series the DTW compares
// (paper 4.1: gravity-free acceleration, angular rate and Euler angles), plus the gesture's
// variation statistics (duration, amplitude, mean orientation; paper 4.2 and 5.2).
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "motion_frame.hpp"
#include "series.hpp"

namespace marionette::recognizer {

// One group of channels of the feature vector and its weight in the local cost.
//   linear_accel  gravity-free acceleration, earth frame (ENU), m/s^2 (3)
//   linear_accel_local  the same turned about the vertical so that the heading at the gesture's
//                 start points north: independent of where the user faces, m/s^2 (3)
//   linear_accel_body   gravity-free acceleration in the sensor frame, m/s^2 (3)
//   gyro          angular rate, rad/s (3)
//   euler         roll, pitch, yaw unwrapped and taken relative to the gesture's first sample, rad (3)
//   rotation      the rotation since the gesture's first sample as a rotation vector in the
//                 sensor frame of that sample (heading-free, no Euler wrap), rad (3)
//   tilt          the earth's up direction in the sensor frame (a unit vector): the orientation
//                 against gravity, heading-free, no Euler singularity (3)
//   accel         raw specific force, m/s^2 (3)              mag    magnetic field, uT (3)
//   extra         the labelled file's channels without a known meaning (as many as it has)
struct feature_channel {
  std::string name;
  double weight = 1.0;
};

struct feature_settings {
  // Default: the paper's gravity-free acceleration (taken relative to the heading at the
  // gesture's start) and angular rate, with the orientation as the hand's tilt against gravity
  // instead of Euler angles: heading-free, and 2 points better within a user (docs/recognizer.md).
  std::vector<feature_channel> channels{{"linear_accel_local", 1.0}, {"gyro", 1.0}, {"tilt", 1.0}};
  // "group" (default): each channel group of each gesture is centred per axis and divided by one
  // standard deviation pooled over its axes, so a vector keeps its direction; "zscore": each axis
  // divided by its own standard deviation; "none": values as they are. A floor keeps still
  // channels from blowing up.
  std::string normalise = "group";
  // Smallest standard deviation used by "zscore", as a fraction of the channel group's unit
  // scale (1 m/s^2, 1 rad/s, 1 rad, 1 uT, 1 for extra).
  double zscore_floor = 0.05;
  // Width of the centred moving average applied to the raw rows of a finished gesture, s (0: off).
  double smoothing = 0.0;
};

// Names accepted in feature_channel::name.
bool is_feature_channel(const std::string& name);

// The gesture as the recognizer keeps it: features plus variation statistics.
struct gesture_sample {
  series features;
  double duration = 0.0;    // s
  double amplitude = 0.0;   // RMS of the motion magnitude (gravity-free accel, else gyro), SI
  vec3 orientation = nan3;  // circular mean of roll, pitch, yaw over the gesture, rad
  unsigned sub_segments = 1;
  // Seconds of padding the segmenter added before and after the stroke (segmentation.padding);
  // duration is the stroke's own, without them.
  double lead = 0.0, trail = 0.0;
  // Per dimension: features = (raw - offset) * scale (scale includes the channel weight), so a
  // live prefix can be put in this gesture's units (early recognition).
  std::vector<double> offset, scale;
};

// Width of each channel group in frames like `sample` (0 when the frames lack it).
std::size_t channel_width(const std::string& name, const motion_frame& sample);

// The channels of `settings` that frames like `sample` carry (others are dropped).
std::vector<feature_channel> available_channels(const feature_settings& settings, const motion_frame& sample);

// Step 1: the raw feature rows of the channels, in order, with weights applied after step 2.
series raw_features(std::span<const motion_frame> frames, const std::vector<feature_channel>& channels);
// Step 1b: a centred moving average over `window` seconds, in place (needs the rows' times).
void smooth_features(series& features, double window);
// Step 2: per-channel normalisation and weights, in place.
void normalise_features(series& features, std::span<const motion_frame> frames,
                        const std::vector<feature_channel>& channels, const feature_settings& settings,
                        std::vector<double>* offset = nullptr, std::vector<double>* scale = nullptr);

// Raw feature rows one frame at a time (the same rows as raw_features). Not thread-safe.
class feature_stream {
 public:
  feature_stream(std::vector<feature_channel> channels, const motion_frame& first);
  std::size_t dims() const { return dims_; }
  void push(const motion_frame& f, double* row);

 private:
  std::vector<feature_channel> channels_;
  std::size_t dims_ = 0, extra_ = 0;
  vec3 euler_prev_{}, euler_unwrapped_{};
  double heading_cos_ = 1.0, heading_sin_ = 0.0;       // of the yaw at the gesture's first frame
  std::array<double, 4> start_q_{1.0, 0.0, 0.0, 0.0};  // orientation at the first frame
};
// Step 3: the variation statistics.
double motion_amplitude(std::span<const motion_frame> frames);
vec3 mean_orientation(std::span<const motion_frame> frames);

// All steps: the gesture sample of a run of frames, whose first `lead` and last `trail` seconds
// are padding around the stroke (features cover all frames, duration and statistics the stroke).
gesture_sample extract_gesture(std::span<const motion_frame> frames, const feature_settings& settings,
                               double lead = 0.0, double trail = 0.0);

// Records the padding around the stroke in `g` and sets its duration to the stroke's own.
void set_padding(gesture_sample& g, double lead, double trail);

// Wraps an angle difference into (-pi, pi].
double wrap_angle(double a);

}  // namespace marionette::recognizer
