#include "sensor/csv_parser.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace marionette::sensor {
namespace {

using field = csv_column::field;

enum class quantity { time, count, rate, accel, mag, temp };

struct column_name {
  std::string_view name;
  field target;
  quantity kind;
};

// Accepted column names; each may carry a unit suffix of its quantity (see unit_scale).
constexpr column_name names[] = {
    {"t", field::t, quantity::time},
    {"time", field::t, quantity::time},
    {"timestamp", field::t, quantity::time},
    {"seq", field::seq, quantity::count},
    {"sequence", field::seq, quantity::count},
    {"gx", field::gx, quantity::rate},
    {"gy", field::gy, quantity::rate},
    {"gz", field::gz, quantity::rate},
    {"gyr_x", field::gx, quantity::rate},
    {"gyr_y", field::gy, quantity::rate},
    {"gyr_z", field::gz, quantity::rate},
    {"gyro_x", field::gx, quantity::rate},
    {"gyro_y", field::gy, quantity::rate},
    {"gyro_z", field::gz, quantity::rate},
    {"ax", field::ax, quantity::accel},
    {"ay", field::ay, quantity::accel},
    {"az", field::az, quantity::accel},
    {"acc_x", field::ax, quantity::accel},
    {"acc_y", field::ay, quantity::accel},
    {"acc_z", field::az, quantity::accel},
    {"accel_x", field::ax, quantity::accel},
    {"accel_y", field::ay, quantity::accel},
    {"accel_z", field::az, quantity::accel},
    {"mx", field::mx, quantity::mag},
    {"my", field::my, quantity::mag},
    {"mz", field::mz, quantity::mag},
    {"mag_x", field::mx, quantity::mag},
    {"mag_y", field::my, quantity::mag},
    {"mag_z", field::mz, quantity::mag},
    {"buttons", field::buttons, quantity::count},
    {"button", field::buttons, quantity::count},
    {"btn", field::buttons, quantity::count},
    {"temp", field::temp, quantity::temp},
    {"temperature", field::temp, quantity::temp},
};

// The factor from the unit named by suffix ("" = the SI default) to SI, or NaN if unknown.
double unit_scale(quantity kind, std::string_view suffix) {
  if (suffix.empty()) return 1.0;
  switch (kind) {
    case quantity::time:
      if (suffix == "_s") return 1.0;
      if (suffix == "_ms") return 1e-3;
      if (suffix == "_us") return 1e-6;
      break;
    case quantity::count:
      break;
    case quantity::rate:
      if (suffix == "_rads") return 1.0;
      if (suffix == "_dps") return deg_to_rad;
      break;
    case quantity::accel:
      if (suffix == "_ms2") return 1.0;
      if (suffix == "_g") return standard_gravity;
      if (suffix == "_mg") return standard_gravity * 1e-3;
      break;
    case quantity::mag:
      if (suffix == "_ut") return 1.0;
      if (suffix == "_gauss") return 100.0;
      if (suffix == "_nt") return 1e-3;
      if (suffix == "_mgauss") return 0.1;
      break;
    case quantity::temp:
      if (suffix == "_c") return 1.0;
      break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool is_identifier(std::string_view s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A column of a header: the longest known name that prefixes it with a valid unit suffix.
// Unknown names are ignored columns; a known name with an unknown unit is an error (nullopt).
std::optional<csv_column> parse_column(std::string_view raw) {
  const std::string name = lower(trim(raw));
  if (!is_identifier(name)) return std::nullopt;
  bool known_prefix = false;
  std::optional<csv_column> best;
  std::size_t best_len = 0;
  for (const column_name& n : names) {
    if (name.size() < n.name.size() || std::string_view(name).substr(0, n.name.size()) != n.name) continue;
    const std::string_view suffix = std::string_view(name).substr(n.name.size());
    if (!suffix.empty() && suffix[0] != '_') continue;
    known_prefix = true;
    const double scale = unit_scale(n.kind, suffix);
    if (!std::isnan(scale) && n.name.size() >= best_len) {
      best = csv_column{n.target, scale};
      best_len = n.name.size();
    }
  }
  if (best) return best;
  if (known_prefix) return std::nullopt;  // e.g. "gx_rpm": a known axis in an unknown unit
  return csv_column{};                    // an extra column, read past
}

bool parse_double(std::string_view s, double& value) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

bool parse_uint(std::string_view s, uint64_t& value) {
  s = trim(s);
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

const std::vector<csv_column>& default_csv_columns() {
  static const std::vector<csv_column> columns{{field::t, 1.0},  {field::gx, 1.0},     {field::gy, 1.0},
                                               {field::gz, 1.0}, {field::ax, 1.0},     {field::ay, 1.0},
                                               {field::az, 1.0}, {field::mx, 1.0},     {field::my, 1.0},
                                               {field::mz, 1.0}, {field::buttons, 1.0}};
  return columns;
}

std::optional<std::vector<csv_column>> parse_csv_header(std::string_view line) {
  std::vector<csv_column> columns;
  std::array<int, 14> seen{};
  while (true) {
    const std::size_t comma = line.find(',');
    const auto column = parse_column(line.substr(0, comma));
    if (!column) return std::nullopt;
    if (column->target != field::ignored && seen[static_cast<int>(column->target)]++ > 0) return std::nullopt;
    columns.push_back(*column);
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  auto has = [&](field f) { return seen[static_cast<int>(f)] > 0; };
  for (field f : {field::gx, field::gy, field::gz, field::ax, field::ay, field::az})
    if (!has(f)) return std::nullopt;
  const int mags = has(field::mx) + has(field::my) + has(field::mz);
  if (mags != 0 && mags != 3) return std::nullopt;
  return columns;
}

csv_parser::csv_parser(const parser_settings& settings)
    : sample_parser(settings), lines_(settings.max_line), split_streams_(settings.headers_split_streams) {}

void csv_parser::feed(std::string_view bytes, double host_t, sample_receiver& out) {
  lines_.feed(
      bytes, [&](std::string_view line) { parse_line(line, host_t, out); },
      [&] { out.on_drop(drop_reason::overlong_line); });
}

void csv_parser::finish(double host_t, sample_receiver& out) {
  lines_.finish([&](std::string_view line) { parse_line(line, host_t, out); },
                [&] { out.on_drop(drop_reason::overlong_line); });
}

void csv_parser::reset() {
  sample_parser::reset();
  lines_.reset();
  header_.clear();
  had_samples_ = new_stream_ = false;
}

void csv_parser::parse_line(std::string_view line, double host_t, sample_receiver& out) {
  const std::string_view body = trim(line);
  if (body.empty() || body.front() == '#') return;
  double first = 0.0;
  const std::string_view first_field = body.substr(0, body.find(','));
  if (!parse_double(first_field, first) && is_identifier(trim(first_field))) {
    // A header line: it replaces the layout (a sensor that reboots may print it again).
    auto columns = parse_csv_header(body);
    if (!columns) return out.on_drop(drop_reason::malformed);
    header_ = std::move(*columns);
    new_stream_ = split_streams_ && (new_stream_ || had_samples_);
    had_samples_ = false;
    return;
  }
  raw_sample raw;
  if (!parse_row(body, raw)) return out.on_drop(drop_reason::malformed);
  if (new_stream_) raw.imu.flags |= MAR_IMU_DISCONTINUITY | MAR_IMU_OTHER_SENSOR;
  new_stream_ = false;
  had_samples_ = true;
  deliver(raw, host_t, out);
}

bool csv_parser::parse_row(std::string_view line, raw_sample& raw) const {
  std::array<std::string_view, 64> fields;
  std::size_t count = 0;
  while (true) {
    if (count == fields.size()) return false;
    const std::size_t comma = line.find(',');
    fields[count++] = line.substr(0, comma);
    if (comma == std::string_view::npos) break;
    line.remove_prefix(comma + 1);
  }
  const std::vector<csv_column>& layout = header_.empty() ? default_csv_columns() : header_;
  std::size_t used = layout.size();
  if (header_.empty()) {
    if (count != 7 && count != 10 && count != 11) return false;
    used = count;
  } else if (count != layout.size()) {
    return false;
  }
  mar_imu_sample& s = raw.imu;
  s.mag[0] = s.mag[1] = s.mag[2] = std::numeric_limits<double>::quiet_NaN();
  s.temperature = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < used; ++i) {
    const csv_column& c = layout[i];
    if (c.target == field::ignored) continue;
    const std::string_view text = fields[i];
    if (c.target == field::seq || c.target == field::buttons) {
      uint64_t n = 0;
      if (!parse_uint(text, n)) return false;
      if (c.target == field::seq) {
        s.seq = n;
        raw.has_seq = true;
      } else {
        if (n > 0xffffffffu) return false;
        s.buttons = static_cast<uint32_t>(n);
      }
      continue;
    }
    double v = 0.0;
    const bool optional =
        c.target == field::mx || c.target == field::my || c.target == field::mz || c.target == field::temp;
    if (optional && trim(text).empty()) continue;  // an empty cell: not measured
    if (!parse_double(text, v)) return false;
    v *= c.scale;
    switch (c.target) {
      case field::t:
        s.t = v, raw.has_time = true;
        break;
      case field::gx:
        s.gyro[0] = v;
        break;
      case field::gy:
        s.gyro[1] = v;
        break;
      case field::gz:
        s.gyro[2] = v;
        break;
      case field::ax:
        s.accel[0] = v;
        break;
      case field::ay:
        s.accel[1] = v;
        break;
      case field::az:
        s.accel[2] = v;
        break;
      case field::mx:
        s.mag[0] = v;
        break;
      case field::my:
        s.mag[1] = v;
        break;
      case field::mz:
        s.mag[2] = v;
        break;
      case field::temp:
        s.temperature = v;
        break;
      default:
        break;
    }
  }
  return true;
}

}  // namespace marionette::sensor
