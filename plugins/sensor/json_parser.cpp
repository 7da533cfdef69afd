#include "sensor/json_parser.hpp"

#include <cmath>
#include <limits>
#include <marionette/json_limits.hpp>
#include <nlohmann/json.hpp>
#include <string>

namespace marionette::sensor {
namespace {

using nlohmann::json;

// The SI factor of key = base + unit suffix, or 0 when key is not base with a known unit.
double key_scale(const std::string& key, std::string_view base,
                 std::initializer_list<std::pair<std::string_view, double>> units) {
  if (key.compare(0, base.size(), base) != 0) return 0.0;
  const std::string_view suffix = std::string_view(key).substr(base.size());
  if (suffix.empty()) return 1.0;
  for (const auto& [name, scale] : units)
    if (suffix == name) return scale;
  return 0.0;
}

bool read_number(const json& value, double scale, double& out) {
  if (!value.is_number()) return false;
  out = value.get<double>() * scale;
  return true;
}

bool read_vector(const json& value, double scale, double (&out)[3]) {
  if (!value.is_array() || value.size() != 3) return false;
  for (int i = 0; i < 3; ++i)
    if (!read_number(value[i], scale, out[i])) return false;
  return true;
}

bool read_uint(const json& value, uint64_t limit, uint64_t& out) {
  if (!value.is_number_unsigned() && !(value.is_number_integer() && value.get<int64_t>() >= 0)) return false;
  out = value.get<uint64_t>();
  return out <= limit;
}

// Fills raw from one decoded object; false when a known key has a wrong type or size.
bool read_sample(const json& object, raw_sample& raw) {
  if (!object.is_object()) return false;
  mar_imu_sample& s = raw.imu;
  s.mag[0] = s.mag[1] = s.mag[2] = std::numeric_limits<double>::quiet_NaN();
  s.temperature = std::numeric_limits<double>::quiet_NaN();
  bool has_gyro = false, has_accel = false;
  for (const auto& [key, value] : object.items()) {
    double scale = 0.0;
    if ((scale = key_scale(key, "t", {{"_s", 1.0}, {"_ms", 1e-3}, {"_us", 1e-6}})) != 0.0) {
      if (!read_number(value, scale, s.t)) return false;
      raw.has_time = true;
    } else if (key == "seq") {
      if (!read_uint(value, std::numeric_limits<uint64_t>::max(), s.seq)) return false;
      raw.has_seq = true;
    } else if ((scale = key_scale(key, "gyro", {{"_rads", 1.0}, {"_dps", deg_to_rad}})) != 0.0) {
      if (!read_vector(value, scale, s.gyro)) return false;
      has_gyro = true;
    } else if ((scale = key_scale(
                    key, "accel",
                    {{"_ms2", 1.0}, {"_g", standard_gravity}, {"_mg", standard_gravity * 1e-3}})) != 0.0) {
      if (!read_vector(value, scale, s.accel)) return false;
      has_accel = true;
    } else if ((scale = key_scale(key, "mag", {{"_ut", 1.0}, {"_gauss", 100.0}, {"_nt", 1e-3}})) != 0.0) {
      if (!value.is_null() && !read_vector(value, scale, s.mag)) return false;
    } else if (key == "buttons") {
      uint64_t b = 0;
      if (!read_uint(value, 0xffffffffu, b)) return false;
      s.buttons = static_cast<uint32_t>(b);
    } else if ((scale = key_scale(key, "temp", {{"_c", 1.0}})) != 0.0) {
      if (!value.is_null() && !read_number(value, scale, s.temperature)) return false;
    }
  }
  return has_gyro && has_accel;
}

}  // namespace

json_parser::json_parser(const parser_settings& settings)
    : sample_parser(settings), lines_(settings.max_line) {}

void json_parser::feed(std::string_view bytes, double host_t, sample_receiver& out) {
  lines_.feed(
      bytes, [&](std::string_view line) { parse_line(line, host_t, out); },
      [&] { out.on_drop(drop_reason::overlong_line); });
}

void json_parser::finish(double host_t, sample_receiver& out) {
  lines_.finish([&](std::string_view line) { parse_line(line, host_t, out); },
                [&] { out.on_drop(drop_reason::overlong_line); });
}

void json_parser::reset() {
  sample_parser::reset();
  lines_.reset();
}

void json_parser::parse_line(std::string_view line, double host_t, sample_receiver& out) {
  std::size_t first = line.find_first_not_of(" \t");
  if (first == std::string_view::npos || line[first] == '#') return;
  const json object = sdk::parse_json_or_discarded(line);
  raw_sample raw;
  if (object.is_discarded() || !read_sample(object, raw)) return out.on_drop(drop_reason::malformed);
  deliver(raw, host_t, out);
}

}  // namespace marionette::sensor
