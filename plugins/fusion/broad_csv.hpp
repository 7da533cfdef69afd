// Reader of ground-truth orientation recordings in the BROAD-style CSV of DESIGN 7.2:
// t, gyr_x..z (rad/s), acc_x..z (m/s^2), mag_x..z (uT, optional), quat_w..z (sensor -> ENU, NaN
// when unknown), movement (1 = scored). Columns are found by name in the header. Pure functions:
// thread-safe.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "quaternion.hpp"

namespace marionette::fusion {

struct broad_row {
  double t = 0.0;
  vec3 gyro{}, accel{}, mag{};
  quat truth{};
  bool has_mag = false;    // the file has mag columns and this row's values are finite
  bool has_truth = false;  // the ground truth is known (not NaN)
  bool movement = false;   // scored by the metric
};

struct broad_recording {
  std::string path;
  std::vector<broad_row> rows;
};

// Thrown for a missing file, a missing column or a malformed value; the message names the file
// (and the line and column for a value).
class broad_csv_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

broad_recording read_broad_csv(const std::string& path);
// Parses CSV text already in memory; name is used in error messages.
broad_recording parse_broad_csv(const std::string& text, const std::string& name);

}  // namespace marionette::fusion
