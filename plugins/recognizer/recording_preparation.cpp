#include "recording_preparation.hpp"

#include <algorithm>
#include <stdexcept>

#include "recording_fusion.hpp"
#include "segmenter.hpp"

namespace marionette::recognizer {

std::vector<motion_frame> gesture_frames(const std::vector<motion_frame>& frames,
                                         const segmentation_settings& s, unsigned* sub_segments, bool* cut,
                                         double* lead, double* trail) {
  if (cut) *cut = false;
  if (sub_segments) *sub_segments = 1;
  if (lead) *lead = 0.0;
  if (trail) *trail = 0.0;
  if (s.mode == "off" || frames.empty()) return frames;
  const auto segments = find_segments(frames, s);
  if (segments.empty()) return frames;
  const double stroke_start = segments.front().start_t, stroke_end = segments.back().end_t;
  double start = stroke_start, end = stroke_end;
  if (!segments.front().by_button) start -= stroke_padding(s, stroke_end - stroke_start);
  if (!segments.back().by_button) end += stroke_trailing_padding(s, stroke_end - stroke_start);
  // A recording with less rest at both ends than the temporal threshold (a pause that short would
  // not end a gesture) is a whole gesture, cut there by whoever made it: a button, an editor, a
  // file of gestures. The thresholds would cut its soft start and end, which padding only guesses.
  const bool rest_before = segments.front().by_button || stroke_start - frames.front().t >= s.merge_gap;
  const bool rest_after = segments.back().by_button || frames.back().t - stroke_end >= s.merge_gap;
  if (!rest_before && !rest_after) return frames;
  std::vector<motion_frame> out;
  for (const auto& f : frames)
    if (f.t >= start && f.t <= end) out.push_back(f);
  if (out.size() < 3) return frames;
  if (cut) *cut = true;
  if (lead) *lead = stroke_start - out.front().t;
  if (trail) *trail = out.back().t - stroke_end;
  if (sub_segments) {
    unsigned n = 0;
    for (const auto& e : segments) n += e.sub_segments;
    *sub_segments = n;
  }
  return out;
}

gesture_sample recorded_gesture(const std::vector<motion_frame>& frames, const recognizer_settings& settings,
                                bool* cut) {
  unsigned subs = 1;
  double lead = 0.0, trail = 0.0;
  const auto gesture = gesture_frames(frames, settings.segmentation, &subs, cut, &lead, &trail);
  gesture_sample g = extract_gesture(gesture, settings.features, lead, trail);
  g.sub_segments = subs;
  return g;
}

std::vector<feature_channel> default_raw_channels(const labelled_file& file) {
  std::vector<feature_channel> c;
  if (file.has_accel) c.push_back({"accel", 1.0});
  if (file.has_gyro) c.push_back({"gyro", 1.0});
  if (file.extra_channels > 0) c.push_back({"extra", 1.0});
  if (c.empty() && file.has_mag) c.push_back({"mag", 1.0});
  return c;
}

preparation prepare_recordings(labelled_file& file, recognizer_settings& settings, bool fusion,
                               bool explicit_channels) {
  if (fusion) {
    // The live path: raw samples through the fusion engine (robust mode, its defaults), then the
    // stage's own features unless the params name others.
    for (auto& r : file.recordings) r.frames = fuse_recording(r.frames);
  } else if (!explicit_channels) {
    settings.features.channels = default_raw_channels(file);
  }
  preparation p;
  const auto& first = file.recordings.front().frames.front();
  for (const auto& c : available_channels(settings.features, first)) p.feature_names.push_back(c.name);
  if (p.feature_names.empty()) throw std::runtime_error("none of the feature channels is in the file");
  for (auto& r : file.recordings) {
    bool cut = false;
    p.samples.push_back(recorded_gesture(r.frames, settings, &cut));
    if (cut) ++p.segmented;
  }
  return p;
}

}  // namespace marionette::recognizer
