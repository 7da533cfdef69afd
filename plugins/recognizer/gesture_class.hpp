// The trained model of one gesture class: its examples, which of them serve as templates, and
// its rejection threshold (paper 4.2). Plain values; not thread-safe to mutate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "features.hpp"

namespace marionette::recognizer {

struct gesture_example {
  std::string id;  // unique within the class, e.g. "e3" or the source recording's name
  gesture_sample sample;
  // Added by template adaptation from a recognition (training.recent_examples), not by the user.
  bool adapted = false;
};

struct gesture_class {
  std::string name;
  std::vector<gesture_example> examples;
  std::vector<std::size_t> templates;  // indices into examples
  double threshold = 0.0;              // normalised DTW distance; above it: null class
  std::string threshold_rule;          // the rule that set it
  bool threshold_fixed = false;        // set by hand: training keeps it
  // Unique over the process, new at every training (train_class): work computed from a copy of the
  // class elsewhere applies only while the class still has the revision the copy had.
  std::uint64_t revision = 0;
  // The distances the threshold was computed from (each of the user's own examples to its nearest
  // other template).
  std::vector<double> training_distances;
  std::vector<std::size_t> training_examples;  // the example (index) each of those is for
  // DTW distances between its examples, from the last training (not saved): retraining reuses
  // those between examples it has ids for, so an added example costs one DTW per other example
  // and a removed one none. Cleared when examples are replaced under the ids they had.
  struct distance_matrix {
    std::vector<std::string> ids;             // the examples the rows are for, in order
    std::vector<std::vector<double>> values;  // ids.size() x ids.size()
  } distances;
};

}  // namespace marionette::recognizer
