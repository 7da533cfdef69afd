// Reader of the labelled gesture CSV (DESIGN 7.3): one row per sample, recordings keyed by
// (split, user, session, gesture, repetition), channels converted to SI units.
#pragma once

#include <map>
#include <ostream>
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
  std::vector<std::string> extra_names;        // the columns of `extra`, in order
  bool has_accel = false, has_gyro = false, has_mag = false, has_quaternion = false;
  bool has_button = false;  // a `button` column: the gesture button held (non-zero) or not
  std::size_t extra_channels = 0;
};

// Reads a labelled gesture CSV; throws std::runtime_error with the line and the reason.
// A `button` column becomes the frames' MAR_BUTTON_GESTURE state, with its press and release on
// the rows where it changes (a recording held from its first row is pressed there).
labelled_file read_labelled_csv(const std::string& path);

// Writes `file` in the same format, readable by read_labelled_csv: the keys it has, t, and the
// frames' raw channels in SI units (accelerometer, gyroscope, magnetometer, extra columns by
// name, the button when the file has one). Quaternion columns are not written back.
void write_labelled_csv(std::ostream& out, const labelled_file& file);

}  // namespace marionette::recognizer
