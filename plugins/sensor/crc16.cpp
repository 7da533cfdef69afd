#include "sensor/crc16.hpp"

#include <array>

namespace marionette::sensor {
namespace {

constexpr std::array<uint16_t, 256> make_table() {
  std::array<uint16_t, 256> table{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint16_t crc = static_cast<uint16_t>(i << 8);
    for (int bit = 0; bit < 8; ++bit)
      crc = static_cast<uint16_t>((crc & 0x8000) ? (crc << 1) ^ 0x1021 : crc << 1);
    table[i] = crc;
  }
  return table;
}

constexpr std::array<uint16_t, 256> table = make_table();

}  // namespace

uint16_t crc16_ccitt(const uint8_t* data, std::size_t size, uint16_t crc) noexcept {
  for (std::size_t i = 0; i < size; ++i)
    crc = static_cast<uint16_t>((crc << 8) ^ table[((crc >> 8) ^ data[i]) & 0xff]);
  return crc;
}

}  // namespace marionette::sensor
