#include "broad_csv.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

namespace marionette::fusion {

namespace {

enum column : int {
  c_t,
  c_gx,
  c_gy,
  c_gz,
  c_ax,
  c_ay,
  c_az,
  c_mx,
  c_my,
  c_mz,
  c_qw,
  c_qx,
  c_qy,
  c_qz,
  c_movement,
  column_count
};
constexpr std::array<const char*, column_count> column_names{
    "t",     "gyr_x", "gyr_y",  "gyr_z",  "acc_x",  "acc_y",  "acc_z",   "mag_x",
    "mag_y", "mag_z", "quat_w", "quat_x", "quat_y", "quat_z", "movement"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.remove_suffix(1);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  return s;
}

bool parse_double(std::string_view s, double& out) {
  s = trim(s);
  if (s.empty()) return false;
  if (s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

broad_recording parse_broad_csv(const std::string& text, const std::string& name) {
  broad_recording rec;
  rec.path = name;
  std::string_view rest(text);
  auto next_line = [&](std::string_view& line) {
    if (rest.empty()) return false;
    const auto nl = rest.find('\n');
    line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
    return true;
  };
  std::string_view header;
  if (!next_line(header)) throw broad_csv_error(name + ": empty file");

  std::array<int, column_count> index;
  index.fill(-1);
  int field_count = 0;
  for (std::string_view h = header;; ++field_count) {
    const auto comma = h.find(',');
    const std::string_view cell = trim(h.substr(0, comma));
    for (int c = 0; c < column_count; ++c)
      if (cell == column_names[c]) index[c] = field_count;
    if (comma == std::string_view::npos) {
      ++field_count;
      break;
    }
    h.remove_prefix(comma + 1);
  }
  for (int c = 0; c < column_count; ++c) {
    if (index[c] >= 0 || (c >= c_mx && c <= c_mz)) continue;
    throw broad_csv_error(name + ": missing column " + column_names[c]);
  }
  const bool mag_columns = index[c_mx] >= 0 && index[c_my] >= 0 && index[c_mz] >= 0;

  // column position -> our column id
  std::vector<int> role(field_count, -1);
  for (int c = 0; c < column_count; ++c)
    if (index[c] >= 0) role[index[c]] = c;

  rec.rows.reserve(text.size() / 90);
  std::array<double, column_count> v{};
  std::string_view line;
  std::size_t line_no = 1;
  while (next_line(line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    int field = 0;
    std::string_view l = line;
    while (true) {
      const auto comma = l.find(',');
      const std::string_view cell = l.substr(0, comma);
      if (field < field_count && role[field] >= 0 && !parse_double(cell, v[role[field]]))
        throw broad_csv_error(name + ":" + std::to_string(line_no) + ": bad value in column " +
                              column_names[role[field]] + ": '" + std::string(trim(cell)) + "'");
      ++field;
      if (comma == std::string_view::npos) break;
      l.remove_prefix(comma + 1);
    }
    if (field != field_count)
      throw broad_csv_error(name + ":" + std::to_string(line_no) + ": expected " +
                            std::to_string(field_count) + " fields, found " + std::to_string(field));
    broad_row row;
    row.t = v[c_t];
    row.gyro = {v[c_gx], v[c_gy], v[c_gz]};
    row.accel = {v[c_ax], v[c_ay], v[c_az]};
    if (mag_columns) {
      row.mag = {v[c_mx], v[c_my], v[c_mz]};
      row.has_mag = std::isfinite(v[c_mx]) && std::isfinite(v[c_my]) && std::isfinite(v[c_mz]);
    }
    row.truth = {v[c_qw], v[c_qx], v[c_qy], v[c_qz]};
    row.has_truth =
        std::isfinite(v[c_qw]) && std::isfinite(v[c_qx]) && std::isfinite(v[c_qy]) && std::isfinite(v[c_qz]);
    row.movement = v[c_movement] == 1.0;
    rec.rows.push_back(row);
  }
  return rec;
}

broad_recording read_broad_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw broad_csv_error(path + ": cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_broad_csv(buffer.str(), path);
}

}  // namespace marionette::fusion
