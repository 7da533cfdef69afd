#include "sensor/binary_codec.hpp"

#include "sensor/crc16.hpp"
#include "test_host.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace marionette::sensor {
namespace {

using testing::collecting_receiver;

mar_imu_sample make_sample(double t, uint64_t seq) {
  mar_imu_sample s{};
  s.t = t;
  s.seq = seq;
  s.gyro[0] = 0.5;
  s.gyro[1] = -1.25;
  s.gyro[2] = 0.0;
  s.accel[0] = 0.0;
  s.accel[1] = 0.0;
  s.accel[2] = 9.75;
  s.mag[0] = 20.0;
  s.mag[1] = 0.0;
  s.mag[2] = -40.0;
  s.temperature = 25.0;
  s.buttons = 1;
  return s;
}

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) {
    out.push_back(digits[c >> 4]);
    out.push_back(digits[c & 15]);
  }
  return out;
}

TEST(SensorBinary, Crc16CheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(crc16_ccitt(reinterpret_cast<const uint8_t*>(check.data()), check.size()), 0x29B1);
}

// The worked example of docs/protocol.md, byte for byte (CRC computed independently with
// Python's binascii.crc_hqx(body, 0xFFFF), which is CRC-16/CCITT-FALSE).
TEST(SensorBinary, WorkedExampleBytes) {
  std::string frame;
  encode_binary_frame(make_sample(1.5, 42), frame);
  ASSERT_EQ(frame.size(), 62u);
  EXPECT_EQ(hex(frame),
            "a55a01342a000000"          // sync A5 5A, type 1, length 52, seq 42
            "60e3160000000000"          // t_us = 1500000
            "0000003f0000a0bf00000000"  // gyro 0.5, -1.25, 0
            "00000000000000000000"
            "1c41"  // accel 0, 0, 9.75
            "0000a0410000000000"
            "0020c2"    // mag 20, 0, -40
            "0000c841"  // temperature 25
            "01000000"  // buttons 1
            "b78f");    // CRC 0x8FB7
}

TEST(SensorBinary, RoundTrip) {
  std::string stream;
  for (int i = 0; i < 5; ++i) encode_binary_frame(make_sample(1.0 + 0.01 * i, 100 + i), stream);
  binary_parser parser({});
  collecting_receiver out;
  parser.feed(stream, 9.0, out);
  ASSERT_EQ(out.samples.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    const mar_imu_sample& s = out.samples[i];
    EXPECT_DOUBLE_EQ(s.t, 1.0 + 0.01 * i);
    EXPECT_EQ(s.seq, 100u + i);
    EXPECT_EQ(s.gyro[1], -1.25);
    EXPECT_EQ(s.accel[2], 9.75);
    EXPECT_EQ(s.mag[2], -40.0);
    EXPECT_EQ(s.temperature, 25.0);
    EXPECT_EQ(s.buttons, 1u);
    EXPECT_EQ(s.flags, MAR_IMU_HAS_MAG | MAR_IMU_HAS_TEMPERATURE);
    EXPECT_EQ(s.host_t, 9.0);
  }
  EXPECT_EQ(out.samples[0].pressed, 1u);
  EXPECT_EQ(out.samples[1].pressed, 0u);
  EXPECT_EQ(out.gaps, 0u);
  EXPECT_EQ(parser.buffered(), 0u);
}

TEST(SensorBinary, NoTimeNoMagNoTemperature) {
  mar_imu_sample s = make_sample(0, 3);
  s.mag[0] = s.mag[1] = s.mag[2] = NAN;
  s.temperature = NAN;
  std::string frame;
  encode_binary_frame(s, frame, /*host_time=*/true);
  binary_parser parser({});
  collecting_receiver out;
  parser.feed(frame, 12.5, out);
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_EQ(out.samples[0].t, 12.5);
  EXPECT_EQ(out.samples[0].flags, MAR_IMU_HOST_TIME);
}

TEST(SensorBinary, ResynchronisesAfterGarbageAndBadFrames) {
  std::string good1, good2, good3, corrupt, other_type, short_imu;
  encode_binary_frame(make_sample(1.0, 1), good1);
  encode_binary_frame(make_sample(2.0, 2), good2);
  encode_binary_frame(make_sample(3.0, 5), good3);
  encode_binary_frame(make_sample(2.5, 3), corrupt);
  corrupt[20] ^= 0x40;  // a flipped bit in the payload
  // A valid frame of an unknown type, and a type-1 frame of the wrong length.
  auto raw_frame = [](uint8_t type, const std::string& payload) {
    std::string f = {'\xA5', '\x5A', static_cast<char>(type), static_cast<char>(payload.size()), 9, 0, 0, 0};
    f += payload;
    const uint16_t crc = crc16_ccitt(reinterpret_cast<const uint8_t*>(f.data()) + 2, f.size() - 2);
    f.push_back(static_cast<char>(crc & 0xff));
    f.push_back(static_cast<char>(crc >> 8));
    return f;
  };
  other_type = raw_frame(7, "hello");
  short_imu = raw_frame(1, std::string(10, '\0'));
  const std::string garbage = "\x01\xA5\xA5garbage\x5A\xA5";
  const std::string stream =
      garbage + good1 + corrupt + "xyz" + other_type + short_imu + good2 + "\xA5" + good3;
  binary_parser parser({});
  collecting_receiver out;
  parser.feed(stream, 0.0, out);
  parser.finish(0.0, out);
  ASSERT_EQ(out.samples.size(), 3u);
  EXPECT_EQ(out.samples[0].seq, 1u);
  EXPECT_EQ(out.samples[1].seq, 2u);
  EXPECT_EQ(out.samples[2].seq, 5u);
  EXPECT_EQ(out.drops.at("bad_crc"), 1u);
  EXPECT_EQ(out.drops.at("unknown_type"), 1u);
  EXPECT_EQ(out.drops.at("malformed"), 1u);
  EXPECT_EQ(out.gaps, 1u);
  EXPECT_EQ(out.missing, 2u);
  EXPECT_EQ(out.garbage, garbage.size() + corrupt.size() + 3 + 1);
}

TEST(SensorBinary, RangeAndFiniteChecksApply) {
  std::string stream;
  mar_imu_sample s = make_sample(1.0, 1);
  s.gyro[0] = 40.0;  // > 2000 dps
  encode_binary_frame(s, stream);
  s = make_sample(2.0, 2);
  s.accel[1] = INFINITY;
  encode_binary_frame(s, stream);
  binary_parser parser({});
  collecting_receiver out;
  parser.feed(stream, 0.0, out);
  EXPECT_TRUE(out.samples.empty());
  EXPECT_EQ(out.drops.at("out_of_range"), 1u);
  EXPECT_EQ(out.drops.at("not_finite"), 1u);
}

TEST(SensorBinary, SplitAtEveryByteBoundary) {
  std::string stream = "junk";
  for (int i = 0; i < 3; ++i) encode_binary_frame(make_sample(1.0 + i, i), stream);
  for (std::size_t a = 0; a <= stream.size(); ++a) {
    for (std::size_t b = a; b <= stream.size(); b += 5) {
      binary_parser parser({});
      collecting_receiver out;
      parser.feed(std::string_view(stream).substr(0, a), 0.0, out);
      parser.feed(std::string_view(stream).substr(a, b - a), 0.0, out);
      parser.feed(std::string_view(stream).substr(b), 0.0, out);
      ASSERT_EQ(out.samples.size(), 3u) << a << " " << b;
      EXPECT_EQ(out.garbage, 4u);
      EXPECT_TRUE(out.drops.empty());
    }
  }
}

TEST(SensorBinary, RandomGarbageForeverKeepsTheBufferBounded) {
  std::mt19937 rng(7);
  std::string chunk(4096, '\0');
  binary_parser parser({});
  collecting_receiver out;
  for (int i = 0; i < 2000; ++i) {
    for (char& c : chunk) c = static_cast<char>(rng() % 4 == 0 ? 0xA5 : rng());
    parser.feed(chunk, 0.0, out);
    ASSERT_LE(parser.buffered(), binary_max_frame);
  }
  std::string good;
  encode_binary_frame(make_sample(1.0, 1), good);
  parser.feed(good + good, 0.0, out);  // the first may be eaten by a pending false sync
  EXPECT_GE(out.samples.size(), 1u);
}

}  // namespace
}  // namespace marionette::sensor
