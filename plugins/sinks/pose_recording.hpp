// A recorded pose stream: the skeleton and every frame, at full precision, and its NDJSON file
// form (the /ws skeleton message on the first line, then one /ws pose message per line, with
// numbers printed so they read back exactly). A recording may also hold the pipeline's other
// streams (sensor samples, motion, gesture events) as ready-made message lines, kept in the order
// they arrived among the poses. Plain values; thread-safe to read.
#pragma once

#include <marionette/plugin.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::sinks {

struct recorded_bone {
  std::string name;
  int32_t parent = -1;
  std::array<double, 3> rest{};
};

struct recorded_frame {
  uint64_t seq = 0;
  double t = 0.0;
  std::array<double, 3> root{};
  std::vector<std::array<double, 4>> rotations;  // w x y z, in skeleton order
};

// A message other than a pose: its NDJSON line (without the newline) and where it goes.
struct recorded_line {
  size_t before_frame = 0;  // the number of frames recorded before it
  std::string text;         // a JSON object with a "type" field
};

struct pose_recording {
  std::vector<recorded_bone> bones;  // parents first
  std::vector<recorded_frame> frames;
  std::vector<recorded_line> lines;  // in arrival order

  // Copies the skeleton (names, parents, rest offsets).
  void set_skeleton(const mar_skeleton& skeleton);
  // Appends the frame (its first bones_count rotations; missing ones are identity).
  void add(const mar_pose_frame& frame);
};

// A malformed recording file; line() is 1-based.
class recording_error : public std::runtime_error {
 public:
  recording_error(int line, const std::string& message);
  int line() const noexcept { return line_; }

 private:
  int line_;
};

// The skeleton line (left out only when the recording has other lines but no bones and no
// frames: a recording of gestures alone), then the frames and lines in arrival order.
std::string to_ndjson(const pose_recording& recording);
// Reads what to_ndjson wrote (and any /ws capture of the same shape: a skeleton line, then pose
// lines and other messages, which are kept in lines as they are). Throws recording_error; a
// recording without a skeleton line is one when require_skeleton is false.
pose_recording parse_ndjson(std::string_view text, bool require_skeleton = true);

}  // namespace marionette::sinks
