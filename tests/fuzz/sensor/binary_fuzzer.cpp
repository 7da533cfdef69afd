// Fuzzes the binary frame decoder: arbitrary bytes in arbitrary chunks; every sample out is
// finite and in range, the buffer never holds more than one frame, and encode -> decode of each
// decoded sample gives it back (and the same bytes when encoded again).
#include "fuzz_invariants.hpp"
#include "sensor/binary_codec.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

using namespace marionette::sensor;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 97;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  binary_parser parser({});
  fuzzing::checking_receiver out;
  for (std::size_t i = 0; i < input.size(); i += chunk) {
    parser.feed(input.substr(i, chunk), 1.0, out);
    fuzzing::require(parser.buffered() < binary_max_frame);
  }
  parser.finish(1.0, out);

  for (const mar_imu_sample& s : out.samples) {
    const bool host_time = (s.flags & MAR_IMU_HOST_TIME) != 0;
    std::string frame;
    encode_binary_frame(s, frame, host_time);
    binary_parser decoder({});
    fuzzing::checking_receiver back;
    decoder.feed(frame, s.host_t, back);
    fuzzing::require(back.samples.size() == 1);
    const mar_imu_sample& b = back.samples[0];
    fuzzing::require(b.seq == (s.seq & 0xffffffffu) && b.buttons == s.buttons && b.flags == s.flags);
    for (int k = 0; k < 3; ++k) {
      fuzzing::require(b.gyro[k] == s.gyro[k] && b.accel[k] == s.accel[k]);
      fuzzing::require(std::memcmp(&b.mag[k], &s.mag[k], sizeof(double)) == 0 ||
                       (std::isnan(b.mag[k]) && std::isnan(s.mag[k])));
    }
    fuzzing::require(host_time || std::fabs(b.t - s.t) <= 1e-6 * std::fmax(1.0, std::fabs(s.t)));
    std::string again;
    encode_binary_frame(b, again, host_time);
    fuzzing::require(again == frame);
  }
  return 0;
}
