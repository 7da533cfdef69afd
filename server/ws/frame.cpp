#include "ws/frame.hpp"

#include <cstdint>
#include <memory>

namespace marionette::ws {

frame_bytes make_frame(std::string_view payload, bool binary) {
  std::string out;
  out.reserve(payload.size() + 10);
  out.push_back(static_cast<char>(0x80 | (binary ? 0x2 : 0x1)));  // FIN, opcode
  const uint64_t n = payload.size();
  // The shortest length form (5.2): 7 bits, then 16, then 64, in network byte order.
  if (n < 126) {
    out.push_back(static_cast<char>(n));
  } else if (n <= 0xffff) {
    out.push_back(static_cast<char>(126));
    for (int shift = 8; shift >= 0; shift -= 8) out.push_back(static_cast<char>((n >> shift) & 0xff));
  } else {
    out.push_back(static_cast<char>(127));
    for (int shift = 56; shift >= 0; shift -= 8) out.push_back(static_cast<char>((n >> shift) & 0xff));
  }
  out.append(payload);
  return std::make_shared<const std::string>(std::move(out));
}

}  // namespace marionette::ws
