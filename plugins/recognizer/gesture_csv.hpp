// Reader of the labelled gesture CSV (DESIGN 7.3): one row per sample, recordings keyed by
// (split, user, session, gesture, repetition), channels converted to SI units.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "motion_frame.hpp"

namespace marionette::recognizer {

// One recording of a labelled file. A plain value.
struct labelled_recording {
  std::map<std::string, std::string> keys;  // split, user, session, gesture, repetition ("" when absent)
  std::string gesture;
  double repetition = 0.0;  // numeric value of `repetition` for ordering (0 when not a number)
  std::vector<motion_frame> frames;
  std::string key(const std::string& column) const {
    const auto it = keys.find(column);
    return it == keys.end() ? std::string() : it->second;
  }
};

struct labelled_file {
  std::vector<labelled_recording> recordings;  // in order of first appearance
  std::vector<std::string> channels;           // the channel columns, as named in the header
  bool has_accel = false, has_gyro = false, has_mag = false, has_quaternion = false;
  std::size_t extra_channels = 0;
};

// Reads a labelled gesture CSV; throws std::runtime_error with the line and the reason.
labelled_file read_labelled_csv(const std::string& path);

}  // namespace marionette::recognizer
