#include "sinks/pose_binary.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace marionette::sinks {

namespace {

template <class T>
void put_le(std::string& out, T value) {
  using U =
      std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
  U bits = std::bit_cast<U>(value);
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((bits >> (8 * i)) & 0xff));
}

template <class T>
T get_le(std::string_view bytes, std::size_t at) {
  using U =
      std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
  U bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) bits |= U(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
  return std::bit_cast<T>(bits);
}

}  // namespace

void encode_pose_binary(const mar_pose_frame& f, std::string& out) {
  const uint32_t n = f.skeleton ? std::min<uint32_t>({f.bone_count, f.skeleton->bone_count, 65535u}) : 0;
  out.reserve(out.size() + pose_binary_header + 16 * n);
  out.append("MPOS", 4);
  put_le(out, pose_binary_version);
  put_le(out, static_cast<uint16_t>(n));
  put_le(out, static_cast<uint64_t>(f.seq));
  put_le(out, f.t);
  for (double v : f.root) put_le(out, static_cast<float>(v));
  for (uint32_t i = 0; i < n; ++i) {
    const double* q = f.rotations[i];
    put_le(out, static_cast<float>(q[1]));
    put_le(out, static_cast<float>(q[2]));
    put_le(out, static_cast<float>(q[3]));
    put_le(out, static_cast<float>(q[0]));
  }
}

std::optional<decoded_pose> decode_pose_binary(std::string_view bytes) {
  if (bytes.size() < pose_binary_header || bytes.substr(0, 4) != "MPOS") return std::nullopt;
  if (get_le<uint16_t>(bytes, 4) != pose_binary_version) return std::nullopt;
  const uint16_t n = get_le<uint16_t>(bytes, 6);
  if (bytes.size() != pose_binary_header + 16u * n) return std::nullopt;
  decoded_pose p;
  p.seq = get_le<uint64_t>(bytes, 8);
  p.t = get_le<double>(bytes, 16);
  for (int k = 0; k < 3; ++k) p.root[k] = get_le<float>(bytes, 24 + 4 * k);
  p.rotations.resize(n);
  for (uint16_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k) p.rotations[i][k] = get_le<float>(bytes, pose_binary_header + 16 * i + 4 * k);
  return p;
}

}  // namespace marionette::sinks
