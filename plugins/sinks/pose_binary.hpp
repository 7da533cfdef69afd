// The binary pose payload of sink.mqtt: little-endian, fixed layout, 36 + 16 * bones bytes
// (340 for the 19-bone avatar). Pure functions; thread-safe.
//
//   offset  size  field
//   0       4     magic "MPOS"
//   4       2     u16 version (1)
//   6       2     u16 bone count n
//   8       8     u64 seq
//   16      8     f64 t (sensor time, s)
//   24      12    f32 root x, y, z (metres, avatar frame)
//   36      16*n  f32 x, y, z, w per bone, in skeleton order
#pragma once

#include <marionette/plugin.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::sinks {

inline constexpr uint16_t pose_binary_version = 1;
inline constexpr std::size_t pose_binary_header = 36;

// Appends the payload of the frame to out.
void encode_pose_binary(const mar_pose_frame& frame, std::string& out);

struct decoded_pose {
  uint64_t seq = 0;
  double t = 0.0;
  std::array<float, 3> root{};
  std::vector<std::array<float, 4>> rotations;  // x y z w
};

// std::nullopt when the magic, version or size is wrong.
std::optional<decoded_pose> decode_pose_binary(std::string_view bytes);

}  // namespace marionette::sinks
