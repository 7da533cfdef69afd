// `marionette gesture-eval` (DESIGN 4 and 7.3): trains templates from a labelled gesture CSV by a
// protocol and classifies the rest with the recognizer's own segmentation, features, training and
// classifier. Thread-safe (no shared state).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace marionette::recognizer {

struct gesture_eval_options {
  std::string csv;
  std::string protocol = "split";  // split | within | leave-one-out
  std::vector<std::string> group;  // grouping columns for within / leave-one-out (default: user)
  int train = 5;                   // training recordings per gesture and group
  std::string templates = "1";     // templates per class: a count or "all"
  bool closed_set = false;         // the nearest template always wins
  bool open_set = false;           // also classify each test recording without its own class
  bool fusion = false;             // run the fusion stage over gyro+accel(+mag) first
  // Each recording is one whole gesture, cut by whoever made the file: the segmenter does not
  // cut it again (its automatic detection of such recordings should agree, docs/recognizer.md).
  bool presegmented = false;
  std::string cut_csv;             // when set, the recordings as the segmenter cut them are written here
  bool json = false;               // one JSON object on `out`
  bool details = false;            // with json: each test recording's nearest classes and verdicts
  std::string params_json = "{}";  // the recognizer.dtw stage params
};

// Runs the evaluation; prints the report on `out`. Returns 0, or 2 with a message on `err` for
// bad input.
int run_gesture_eval(const gesture_eval_options& options, std::ostream& out, std::ostream& err);

}  // namespace marionette::recognizer
