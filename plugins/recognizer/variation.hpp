// Variation features of a gesture relative to the template it matched (paper 4.2 and 5.2): how
// the gesture was performed (speed, duration, amplitude, orientation). Pure; thread-safe.
#pragma once

#include "features.hpp"

namespace marionette::recognizer {

struct variation {
  double speed = not_a_number;      // template duration / gesture duration (1.5 = 1.5x faster)
  double duration = not_a_number;   // gesture duration, s
  double amplitude = not_a_number;  // gesture RMS motion / template RMS motion
  vec3 orientation = nan3;          // mean orientation offset from the template, rad
};

// Of a finished gesture.
variation compare_to_template(const gesture_sample& gesture, const gesture_sample& templ);

// Of a gesture in progress: `elapsed` seconds and `amplitude` so far, against the template's
// first `matched` rows.
variation compare_prefix(double elapsed, double amplitude, const vec3& orientation,
                         const gesture_sample& templ, std::size_t matched);

}  // namespace marionette::recognizer
