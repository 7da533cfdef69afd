// The binary wire format: little-endian frames with a sync word, length, type, sequence number
// and CRC-16 (docs/protocol.md has the layout byte by byte and a worked example).
//
//   offset size  field
//   0      2     sync 0xA5 0x5A
//   2      1     type (1 = IMU sample)
//   3      1     payload length N (52 for type 1)
//   4      4     sequence number, uint32
//   8      N     payload
//   8+N    2     CRC-16/CCITT-FALSE of bytes 2 .. 8+N-1 (type, length, sequence, payload)
//
// Type 1 payload: t_us uint64 (microseconds, at most 2^53; all ones = no time), gyro float32[3] rad/s,
// accel float32[3] m/s^2, mag float32[3] uT (NaN = absent), temperature float32 degC (NaN =
// absent), buttons uint32.
#pragma once

#include "sensor/sample_parser.hpp"

#include <cstdint>
#include <string>
#include <string_view>

namespace marionette::sensor {

inline constexpr uint8_t binary_sync0 = 0xA5;
inline constexpr uint8_t binary_sync1 = 0x5A;
inline constexpr uint8_t binary_type_imu = 1;
inline constexpr std::size_t binary_header_size = 8;
inline constexpr std::size_t binary_imu_payload_size = 52;
inline constexpr std::size_t binary_max_frame = binary_header_size + 255 + 2;
inline constexpr uint64_t binary_no_time = ~uint64_t{0};

// Appends the frame of sample (type 1) to out. With host_time, the frame carries no time. The
// sequence number is sample.seq modulo 2^32; t is rounded to whole microseconds (t must be >= 0).
void encode_binary_frame(const mar_imu_sample& sample, std::string& out, bool host_time = false);

// Incremental frame decoder: scans for the sync word, waits for a whole frame, checks its CRC,
// and on a mismatch moves one byte on and scans again, so it resynchronises after any garbage.
// Its buffer never holds more than one chunk slice plus one frame. Not thread-safe: one per source.
class binary_parser final : public sample_parser {
 public:
  explicit binary_parser(const parser_settings& settings);

  void feed(std::string_view bytes, double host_t, sample_receiver& out) override;
  void finish(double host_t, sample_receiver& out) override;
  void reset() override;

  std::size_t buffered() const { return buffer_.size(); }

 private:
  void scan(double host_t, sample_receiver& out);
  void decode_frame(const uint8_t* frame, std::size_t payload_size, double host_t, sample_receiver& out);

  std::string buffer_;
};

}  // namespace marionette::sensor
