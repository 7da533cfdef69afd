// BVH motion files: loader, writer and forward kinematics.
//
// The loader accepts any channel order and count per joint, End Site blocks, CRLF or LF line
// endings, and reports malformed input with its line number (bvh_error). Rotation curves are
// unwrapped (a jump of more than 180 degrees between frames is taken as a +-360 wrap). Position
// channels of non-root joints are kept in the data but ignored by forward kinematics unless the
// caller asks for them (some files store absolute positions on every joint, which would double
// every bone if added to the offsets). Values are immutable after loading; thread-safe to read.
#pragma once

#include "rotation.hpp"

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::synthesizer {

// A malformed BVH text; line() is 1-based (0 when the problem is not tied to one line).
class bvh_error : public std::runtime_error {
 public:
  bvh_error(int line, const std::string& message);
  int line() const noexcept { return line_; }

 private:
  int line_;
};

enum class bvh_channel { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

struct bvh_joint {
  std::string name;
  int parent = -1;                    // index into bvh_motion::joints, -1 for the root
  vec3 offset = vec3::Zero();         // from the parent, file units
  std::vector<bvh_channel> channels;  // in file order
  int first_channel = 0;              // index of channels[0] in a frame row
  bool has_end_site = false;
  vec3 end_site = vec3::Zero();
};

struct bvh_motion {
  std::vector<bvh_joint> joints;  // parents before children (file order)
  int channel_count = 0;
  int frame_count = 0;
  double frame_time = 0.0;     // seconds per frame
  std::vector<double> values;  // frame_count rows of channel_count values, degrees / file units

  double value(int frame, int channel) const { return values[size_t(frame) * channel_count + channel]; }
  double& value(int frame, int channel) { return values[size_t(frame) * channel_count + channel]; }
  int find(std::string_view name) const;  // joint index by exact name, -1 when absent
};

struct bvh_load_settings {
  bool unwrap_rotations = true;  // remove +-360 degree jumps in rotation channels
};

// Parses a BVH text. Throws bvh_error with the line number on malformed input.
bvh_motion parse_bvh(std::string_view text, const bvh_load_settings& settings = {});
// Reads and parses a file; a read failure is a bvh_error with line 0.
bvh_motion load_bvh_file(const std::string& path, const bvh_load_settings& settings = {});

// Writes a BVH text that parse_bvh (and three.js's BVHLoader) reads back to the same motion.
// Values are printed with 10 significant digits.
std::string write_bvh(const bvh_motion& motion);

// How forward kinematics treats position channels.
struct fk_settings {
  bool non_root_positions = false;  // add position channels of non-root joints to their offsets
  int motion_root = -1;             // a non-root joint whose position channels replace its offset
                                    // (files that carry the root translation on a child joint)
};

// Local rotation of joint j at frame f: the rotation channels multiplied in file order.
quat bvh_local_rotation(const bvh_motion& motion, int joint, int frame);
// Local translation of joint j at frame f (offset, plus channels per the settings).
vec3 bvh_local_translation(const bvh_motion& motion, int joint, int frame, const fk_settings& settings = {});

// World orientation and position of every joint at one frame.
struct bvh_pose {
  std::vector<quat> rotation;
  std::vector<vec3> position;
};
bvh_pose bvh_forward_kinematics(const bvh_motion& motion, int frame, const fk_settings& settings = {});

}  // namespace marionette::synthesizer
