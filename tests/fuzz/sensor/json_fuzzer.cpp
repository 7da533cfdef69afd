// Fuzzes the json-lines parser: arbitrary bytes in arbitrary chunks; every sample out is finite
// and in range, and each sample written back as json parses to itself.
#include "fuzz_invariants.hpp"
#include "sensor/json_parser.hpp"
#include "sensor/sample_writer.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

using namespace marionette::sensor;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::size_t chunk = 1 + data[0] % 61;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  parser_settings settings;
  settings.max_line = 512;
  json_parser parser(settings);
  fuzzing::checking_receiver out;
  for (std::size_t i = 0; i < input.size(); i += chunk) {
    parser.feed(input.substr(i, chunk), 1.0, out);
    fuzzing::require(parser.buffered() <= settings.max_line + 1);
  }
  parser.finish(1.0, out);

  std::string text;
  for (const mar_imu_sample& s : out.samples) append_json_line(s, text);
  settings.max_line = 4096;
  json_parser again(settings);
  fuzzing::checking_receiver back;
  again.feed(text, 1.0, back);
  fuzzing::require(back.samples.size() == out.samples.size());
  for (std::size_t i = 0; i < out.samples.size(); ++i) {
    const mar_imu_sample &a = out.samples[i], &b = back.samples[i];
    // A host-time sample is written with its time, which reads back as sensor time.
    fuzzing::require(a.t == b.t && a.buttons == b.buttons && (a.flags & ~MAR_IMU_HOST_TIME) == b.flags);
    for (int k = 0; k < 3; ++k) fuzzing::require(a.gyro[k] == b.gyro[k] && a.accel[k] == b.accel[k]);
  }
  return 0;
}
