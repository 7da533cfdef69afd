// Fuzzes the BVH loader: any input either fails with a bvh_error or loads; a loaded motion
// written and loaded again gives the same structure and values (within the writer's precision),
// a second write is byte-identical to the first, and unwrapped curves have no jump over 180 degrees.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "bvh.hpp"

using namespace marionette::synthesizer;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 1 << 16) return 0;
  bvh_motion a;
  try {
    a = parse_bvh(std::string_view(reinterpret_cast<const char*>(data), size), {.unwrap_rotations = false});
  } catch (const bvh_error&) {
    return 0;
  }
  if (size_t(a.frame_count) * size_t(a.channel_count) != a.values.size()) std::abort();
  const std::string text = write_bvh(a);
  bvh_motion b;
  try {
    b = parse_bvh(text, {.unwrap_rotations = false});
  } catch (const bvh_error&) {
    std::abort();  // the writer's output must always load
  }
  if (a.joints.size() != b.joints.size() || a.frame_count != b.frame_count ||
      a.values.size() != b.values.size())
    std::abort();
  for (size_t i = 0; i < a.joints.size(); ++i)
    if (a.joints[i].name != b.joints[i].name || a.joints[i].parent != b.joints[i].parent ||
        a.joints[i].channels != b.joints[i].channels)
      std::abort();
  for (size_t i = 0; i < a.values.size(); ++i)
    if (std::abs(a.values[i] - b.values[i]) > 1e-6 * std::max(1.0, std::abs(a.values[i]))) std::abort();
  if (write_bvh(b) != text) std::abort();
  // Unwrapping leaves no jump above 180 degrees between frames.
  const bvh_motion u = parse_bvh(text);
  for (const bvh_joint& j : u.joints)
    for (size_t k = 0; k < j.channels.size(); ++k)
      if (j.channels[k] >= bvh_channel::x_rotation)
        for (int f = 1; f < u.frame_count; ++f) {
          const double jump =
              std::abs(u.value(f, j.first_channel + int(k)) - u.value(f - 1, j.first_channel + int(k)));
          if (jump > 180.0 * (1.0 + 1e-9) && std::abs(u.value(f, j.first_channel + int(k))) < 1e12)
            std::abort();
        }
  return 0;
}
