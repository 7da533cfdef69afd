#include "sensor/sample_writer.hpp"

#include "sensor/binary_codec.hpp"

#include <fmt/format.h>

#include <iterator>

namespace marionette::sensor {

const char* csv_record_header() noexcept { return "t,seq,gx,gy,gz,ax,ay,az,mx,my,mz,buttons,temp_c\n"; }

void append_csv_line(const mar_imu_sample& s, std::string& out) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{},{},{},{},{},{},{},{},", s.t, s.seq, s.gyro[0], s.gyro[1], s.gyro[2], s.accel[0],
                 s.accel[1], s.accel[2]);
  if (s.flags & MAR_IMU_HAS_MAG)
    fmt::format_to(it, "{},{},{},", s.mag[0], s.mag[1], s.mag[2]);
  else
    out.append(",,,");
  fmt::format_to(it, "{},", s.buttons);
  if (s.flags & MAR_IMU_HAS_TEMPERATURE) fmt::format_to(it, "{}", s.temperature);
  out.push_back('\n');
}

void append_json_line(const mar_imu_sample& s, std::string& out) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, R"({{"t":{},"seq":{},"gyro":[{},{},{}],"accel":[{},{},{}],)", s.t, s.seq, s.gyro[0],
                 s.gyro[1], s.gyro[2], s.accel[0], s.accel[1], s.accel[2]);
  if (s.flags & MAR_IMU_HAS_MAG)
    fmt::format_to(it, R"("mag":[{},{},{}],)", s.mag[0], s.mag[1], s.mag[2]);
  else
    out.append(R"("mag":null,)");
  fmt::format_to(it, R"("buttons":{})", s.buttons);
  if (s.flags & MAR_IMU_HAS_TEMPERATURE) fmt::format_to(it, R"(,"temp":{})", s.temperature);
  out.append("}\n");
}

void append_sample(wire_format format, const mar_imu_sample& s, std::string& out) {
  switch (format) {
    case wire_format::csv:
      return append_csv_line(s, out);
    case wire_format::json:
      return append_json_line(s, out);
    case wire_format::binary:
      return encode_binary_frame(s, out, (s.flags & MAR_IMU_HOST_TIME) != 0);
  }
}

}  // namespace marionette::sensor
