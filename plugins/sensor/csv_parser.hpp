// The csv wire format: one sample per line, optional header lines naming columns and units.
#pragma once

#include "sensor/line_splitter.hpp"
#include "sensor/sample_parser.hpp"

#include <optional>
#include <string_view>
#include <vector>

namespace marionette::sensor {

// Where one csv column goes, and the factor that turns its unit into SI.
struct csv_column {
  enum class field { ignored, t, seq, gx, gy, gz, ax, ay, az, mx, my, mz, buttons, temp };
  field target = field::ignored;
  double scale = 1.0;  // value_si = value_on_wire * scale
};

// A header line parsed into columns, e.g. "t_ms,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps".
// Returns nullopt when the line is not a valid header (unknown unit, duplicate or missing
// gyro/accel axes, an incomplete magnetometer). Unknown column names are kept as ignored columns,
// so files with extra columns (BROAD's quat_w.., movement) read as they are.
std::optional<std::vector<csv_column>> parse_csv_header(std::string_view line);

// The default layout, t,gx,gy,gz,ax,ay,az,mx,my,mz[,buttons] in s, rad/s, m/s^2, uT.
const std::vector<csv_column>& default_csv_columns();

// Incremental csv parser. Without a header, lines of 7 (t, gyro, accel), 10 (plus mag) or 11
// (plus buttons) fields use the default layout; after a header line, every line must have as
// many fields as the header. Blank lines and lines starting with '#' are skipped. With
// parser_settings::headers_split_streams, a header after rows starts a new stream: the next row
// carries MAR_IMU_DISCONTINUITY, so fusion starts afresh instead of gliding from one recording's
// orientation to the next one's as if the hand had moved.
// Not thread-safe: one per source.
class csv_parser final : public sample_parser {
 public:
  explicit csv_parser(const parser_settings& settings);

  void feed(std::string_view bytes, double host_t, sample_receiver& out) override;
  void finish(double host_t, sample_receiver& out) override;
  void reset() override;

  // Bytes held for an unfinished line; never more than max_line + 1.
  std::size_t buffered() const { return lines_.buffered(); }

  // Parses one line without its newline (exposed for tests and the replay of whole files).
  void parse_line(std::string_view line, double host_t, sample_receiver& out);

 private:
  bool parse_row(std::string_view line, raw_sample& raw) const;

  line_splitter lines_;
  std::vector<csv_column> header_;  // empty: default layout
  bool split_streams_;
  bool had_samples_ = false;  // a row was read since the start or the last header
  bool new_stream_ = false;   // a header came after rows: the next row starts a new stream
};

}  // namespace marionette::sensor
