// CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor), as used by the
// binary wire format. check("123456789") = 0x29B1.
#pragma once

#include <cstddef>
#include <cstdint>

namespace marionette::sensor {

uint16_t crc16_ccitt(const uint8_t* data, std::size_t size, uint16_t crc = 0xFFFF) noexcept;

}  // namespace marionette::sensor
