// The binary pose layout "MPOS", shared by the daemon's /ws?encoding=binary stream and sink.mqtt's
// binary payloads: one implementation, so both always send the same bytes. Little-endian, fixed
// layout, 36 + 16 * n bytes for n bones (340 for the 19-bone avatar):
//
//   offset  size  field
//   0       4     magic "MPOS"
//   4       2     u16 version (1)
//   6       2     u16 bone count n
//   8       8     u64 seq
//   16      8     f64 t (sensor time, s)
//   24      12    f32 root x, y, z (metres, avatar frame)
//   36      16*n  f32 x, y, z, w per bone, in skeleton order (the order of GET /api/skeleton)
//
// Header-only, plain C++ on the ABI's mar_pose_frame. Pure functions; thread-safe.
#pragma once

#include <marionette/plugin.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace marionette::mpos {

inline constexpr uint16_t version = 1;
inline constexpr std::size_t header_size = 36;
inline constexpr std::size_t bytes_per_bone = 16;
inline constexpr uint32_t max_bones = 65535;  // the u16 bone count

// Size of a frame of n bones.
constexpr std::size_t frame_size(std::size_t n) { return header_size + bytes_per_bone * n; }

namespace detail {

template <class T>
using bits_of =
    std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;

// Byte by byte, so the layout does not depend on the host's endianness or alignment.
template <class T>
void put_le(std::string& out, T value) {
  const auto bits = std::bit_cast<bits_of<T>>(value);
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

template <class T>
T get_le(std::string_view bytes, std::size_t at) {
  bits_of<T> bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i)
    bits |= static_cast<bits_of<T>>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  return std::bit_cast<T>(bits);
}

}  // namespace detail

// Appends the frame to out. Bones beyond the skeleton's count (or the u16 limit) are left out,
// and so is every bone of a frame without a skeleton: the count field always tells the truth.
inline void encode(const mar_pose_frame& frame, std::string& out) {
  const uint32_t n = frame.skeleton && frame.rotations
                         ? std::min({frame.bone_count, frame.skeleton->bone_count, max_bones})
                         : 0;
  out.reserve(out.size() + frame_size(n));
  out.append("MPOS", 4);
  detail::put_le(out, version);
  detail::put_le(out, static_cast<uint16_t>(n));
  detail::put_le(out, static_cast<uint64_t>(frame.seq));
  detail::put_le(out, frame.t);
  for (double v : frame.root) detail::put_le(out, static_cast<float>(v));
  for (uint32_t i = 0; i < n; ++i) {
    const double* q = frame.rotations[i];  // w x y z inside, x y z w on the wire
    detail::put_le(out, static_cast<float>(q[1]));
    detail::put_le(out, static_cast<float>(q[2]));
    detail::put_le(out, static_cast<float>(q[3]));
    detail::put_le(out, static_cast<float>(q[0]));
  }
}

inline std::string encode(const mar_pose_frame& frame) {
  std::string out;
  encode(frame, out);
  return out;
}

// A frame read back from its bytes.
struct decoded_pose {
  uint64_t seq = 0;
  double t = 0.0;
  std::array<float, 3> root{};
  std::vector<std::array<float, 4>> rotations;  // x y z w, in skeleton order
};

// std::nullopt when the magic, the version or the size is wrong.
inline std::optional<decoded_pose> decode(std::string_view bytes) {
  if (bytes.size() < header_size || bytes.substr(0, 4) != "MPOS") return std::nullopt;
  if (detail::get_le<uint16_t>(bytes, 4) != version) return std::nullopt;
  const uint16_t n = detail::get_le<uint16_t>(bytes, 6);
  if (bytes.size() != frame_size(n)) return std::nullopt;
  decoded_pose p;
  p.seq = detail::get_le<uint64_t>(bytes, 8);
  p.t = detail::get_le<double>(bytes, 16);
  for (std::size_t k = 0; k < 3; ++k) p.root[k] = detail::get_le<float>(bytes, 24 + 4 * k);
  p.rotations.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t k = 0; k < 4; ++k)
      p.rotations[i][k] = detail::get_le<float>(bytes, header_size + bytes_per_bone * i + 4 * k);
  return p;
}

}  // namespace marionette::mpos
