// Recognition of a finished gesture (paper 4.2): the nearest template over all classes; the
// gesture is that class when the distance is within the class's threshold, else the null class.
// Pure functions over a const set of classes; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "dtw.hpp"
#include "gesture_class.hpp"

namespace marionette::recognizer {

struct classifier_settings {
  dtw_settings dtw;
  std::size_t candidates = 3;  // nearest classes reported with each result
  bool null_class = true;      // false: the nearest class always wins (closed set)
  // Ratio test (open set): the nearest class is accepted only when its distance is at most this
  // fraction of the second-nearest class's (an unknown gesture tends to sit about as far from
  // two known classes). 1 or more turns it off; it needs two classes to apply.
  double max_ratio = 1.0;
  bool lower_bounds = true;  // skip templates whose exact lower bound cannot win
  // Rank the second-nearest class exactly even when `candidates` is 1 (template adaptation checks
  // that a recognition is unambiguous against it).
  bool rank_second = false;
};

struct candidate {
  std::size_t class_index = 0;
  std::size_t example_index = 0;  // the class's nearest template (index into its examples)
  double distance = dtw_infinity;
  double threshold = dtw_infinity;
};

struct classification {
  bool accepted = false;
  std::vector<candidate> candidates;  // best first; candidates[0] is the nearest class
  std::size_t comparisons = 0;        // full or abandoned DTW runs
  std::size_t pruned = 0;             // templates skipped by a lower bound
  std::size_t ranked = 0;             // how many nearest classes were ranked exactly
  bool unguarded = false;             // closed set: every pair failed the length guard, compared anyway
};

// Classifies `query` against the classes; `skip_class` (an index, or -1) is left out (open-set
// evaluation).
classification classify(const std::vector<gesture_class>& classes, const series& query,
                        const classifier_settings& settings, long skip_class = -1);

// What classify(classes, query, settings, skip_class) gives, read off `full`, classify's answer for
// the same query and classes with no class skipped (its settings may differ in null_class alone),
// when `full` ranks enough classes to tell; nullopt when it does not. The evaluation asks each
// recording twice (with and without the null class, or without its own class), and this saves
// the second search. Candidates beyond those `full` holds are not reported.
std::optional<classification> reclassify(const classification& full, const classifier_settings& settings,
                                         long skip_class = -1);

}  // namespace marionette::recognizer
