// The live recognizer: segments the motion stream, recognizes each finished gesture once
// (recognized or rejected), and reports partial matches while a gesture is in progress (early
// recognition by open-end DTW against template prefixes). Not thread-safe: one per pipeline,
// driven from the pipeline thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "classifier.hpp"
#include "dtw.hpp"
#include "segmenter.hpp"
#include "settings.hpp"
#include "variation.hpp"

namespace marionette::recognizer {

struct report_candidate {
  std::string name;
  double distance, threshold;
};

// One event, in the project's terms (the stage turns it into a mar_gesture_event).
struct gesture_report {
  mar_gesture_kind kind = MAR_GESTURE_START;
  double t = 0.0;
  std::string name;  // empty for start and end
  double distance = not_a_number, threshold = not_a_number;
  double start_t = 0.0, end_t = 0.0, progress = not_a_number;
  variation var;
  unsigned sub_segments = 0;
  std::vector<report_candidate> candidates;
  // end and recognized: the finished gesture (what a recording keeps as an example, and template
  // adaptation as a recent one).
  std::shared_ptr<const gesture_sample> sample;
};

class live_recognizer {
 public:
  // `classes` must outlive the recognizer; call classes_changed() after editing them.
  live_recognizer(const recognizer_settings& settings, const std::vector<gesture_class>* classes);

  // One frame in, the events it caused out (in order).
  std::vector<gesture_report> push(const motion_frame& f);
  // Ends a gesture in progress (REST-delimited recording, shutdown).
  std::vector<gesture_report> flush();
  void classes_changed();
  bool in_gesture() const { return segmenter_.in_gesture(); }

 private:
  struct prefix_match {
    std::size_t class_index, example_index;
    open_end_matcher matcher;
    double lead;  // the template's padding before its stroke: the matcher starts that early
  };
  void begin_partials();
  void feed_partials(const motion_frame& f, std::vector<gesture_report>& out);
  void on_segment(const segment_event& e, double t, std::vector<gesture_report>& out);
  // Where the partial matches of a segment begin: its start, less the largest padding for a
  // threshold segment.
  double cut_start(const segment_event& e) const;

  recognizer_settings settings_;
  const std::vector<gesture_class>* classes_;
  segmenter segmenter_;
  std::vector<motion_frame> buffer_;
  // Early recognition state of the gesture in progress.
  std::unique_ptr<feature_stream> stream_;
  std::vector<prefix_match> matches_;
  std::vector<double> raw_row_, row_;
  double last_partial_t_ = -1e300, energy_ = 0.0;
  std::size_t frames_in_gesture_ = 0;
  double start_t_ = 0.0;
};

}  // namespace marionette::recognizer
