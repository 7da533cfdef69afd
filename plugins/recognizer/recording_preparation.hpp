// Turns the recordings of a labelled file into gesture samples the way the live stage does:
// (optional fusion), segmentation, feature extraction. Used by the eval and the tests.
#pragma once

#include <string>
#include <vector>

#include "features.hpp"
#include "gesture_csv.hpp"
#include "settings.hpp"

namespace marionette::recognizer {

struct preparation {
  std::vector<gesture_sample> samples;     // one per recording, in file order
  std::vector<std::string> feature_names;  // the channel groups used
  std::size_t segmented = 0;               // recordings cut by the segmenter (others kept whole)
};

// The frames of the gesture in a recording: from the first segment's start to the last one's
// end (sub-segments are the segments in between), or all frames when nothing is found or the
// segmentation mode is "off".
// With segmentation.padding the cut starts that much earlier and ends up to that much later
// (bounded by the recording and by merge_gap after the end); `lead` and `trail` get the padding
// actually added.
std::vector<motion_frame> gesture_frames(const std::vector<motion_frame>& frames,
                                         const segmentation_settings& s, unsigned* sub_segments = nullptr,
                                         bool* cut = nullptr, double* lead = nullptr,
                                         double* trail = nullptr);

// The cut gesture of a recording, featurised, with its padding recorded (see set_padding).
gesture_sample recorded_gesture(const std::vector<motion_frame>& frames, const recognizer_settings& settings,
                                bool* cut = nullptr);

// Without fusion and without an explicit channel list, the features are the raw channels the
// file has: accel, gyro and its other channels (the magnetometer's absolute heading is left out).
std::vector<feature_channel> default_raw_channels(const labelled_file& file);

// Fusion runs over the recordings' frames when `fusion` is set; throws std::runtime_error when
// the fusion stage is not available.
preparation prepare_recordings(labelled_file& file, recognizer_settings& settings, bool fusion,
                               bool explicit_channels);

}  // namespace marionette::recognizer
