// The json wire format: one JSON object per line.
#pragma once

#include "sensor/line_splitter.hpp"
#include "sensor/sample_parser.hpp"

#include <string_view>

namespace marionette::sensor {

// Incremental parser of lines such as
//   {"t":1.25,"seq":7,"gyro":[0.1,0,0],"accel":[0,0,9.81],"mag":[20,0,-40],"buttons":1,"temp":24.5}
// gyro and accel are required; t, seq, mag (null or absent = not measured), buttons and temp are
// optional. A key may name its unit like a csv column: t_ms, t_us, gyro_dps, accel_g, mag_gauss,
// temp_c. Unknown keys are ignored. Not thread-safe: one per source.
class json_parser final : public sample_parser {
 public:
  explicit json_parser(const parser_settings& settings);

  void feed(std::string_view bytes, double host_t, sample_receiver& out) override;
  void finish(double host_t, sample_receiver& out) override;
  void reset() override;

  // Bytes held for an unfinished line; never more than max_line + 1.
  std::size_t buffered() const { return lines_.buffered(); }

  void parse_line(std::string_view line, double host_t, sample_receiver& out);

 private:
  line_splitter lines_;
};

}  // namespace marionette::sensor
