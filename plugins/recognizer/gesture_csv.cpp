#include "gesture_csv.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace marionette::recognizer {

namespace {

std::vector<std::string> split_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end;
}

// Where a channel column goes and the factor that makes it SI.
struct column_map {
  enum target_t { accel, gyro, mag, quat, extra } target = extra;
  int axis = 0;
  double factor = 1.0;
};

column_map map_column(const std::string& name) {
  auto base_unit = [&](std::string& base, std::string& unit) {
    const auto us = name.find('_');
    base = name.substr(0, us);
    unit = us == std::string::npos ? "" : name.substr(us + 1);
  };
  std::string base, unit;
  base_unit(base, unit);
  column_map m;
  if (base.size() == 2 && std::string("xyz").find(base[1]) != std::string::npos) {
    const int axis = base[1] - 'x';
    if (base[0] == 'a' && (unit.empty() || unit == "ms2" || unit == "g"))
      return {column_map::accel, axis, unit == "g" ? standard_gravity : 1.0};
    if (base[0] == 'g' && (unit.empty() || unit == "rads" || unit == "dps"))
      return {column_map::gyro, axis, unit == "dps" ? std::numbers::pi / 180.0 : 1.0};
    if (base[0] == 'm' && (unit.empty() || unit == "ut")) return {column_map::mag, axis, 1.0};
  }
  if (name == "qw") return {column_map::quat, 0, 1.0};
  if (name == "qx") return {column_map::quat, 1, 1.0};
  if (name == "qy") return {column_map::quat, 2, 1.0};
  if (name == "qz") return {column_map::quat, 3, 1.0};
  return m;
}

// Roll, pitch, yaw (aerospace ZYX) of a unit quaternion w x y z.
vec3 euler_of(const double q[4]) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  const double roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
  const double s = std::clamp(2.0 * (w * y - z * x), -1.0, 1.0);
  const double yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
  return {roll, std::asin(s), yaw};
}

}  // namespace

labelled_file read_labelled_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  const auto header = split_line(line);
  int col_user = -1, col_gesture = -1, col_rep = -1, col_t = -1, col_session = -1, col_split = -1,
      col_button = -1;
  std::vector<std::pair<int, column_map>> channels;
  labelled_file file;
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    const auto& h = header[i];
    if (h == "user")
      col_user = i;
    else if (h == "gesture")
      col_gesture = i;
    else if (h == "repetition")
      col_rep = i;
    else if (h == "t")
      col_t = i;
    else if (h == "session")
      col_session = i;
    else if (h == "split")
      col_split = i;
    else if (h == "button")
      col_button = i;
    else {
      const column_map m = map_column(h);
      channels.emplace_back(i, m);
      file.channels.push_back(h);
      if (m.target == column_map::accel) file.has_accel = true;
      if (m.target == column_map::gyro) file.has_gyro = true;
      if (m.target == column_map::mag) file.has_mag = true;
      if (m.target == column_map::quat) file.has_quaternion = true;
      if (m.target == column_map::extra) {
        ++file.extra_channels;
        file.extra_names.push_back(h);
      }
    }
  }
  for (auto [col, name] : {std::pair{col_user, "user"}, std::pair{col_gesture, "gesture"},
                           std::pair{col_rep, "repetition"}, std::pair{col_t, "t"}})
    if (col < 0) throw std::runtime_error(path + ": missing required column \"" + name + "\"");
  file.has_button = col_button >= 0;
  if (channels.empty()) throw std::runtime_error(path + ": no channel columns");

  std::map<std::string, std::size_t> index;
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto cells = split_line(line);
    if (cells.size() != header.size())
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": expected " +
                               std::to_string(header.size()) + " columns, found " +
                               std::to_string(cells.size()));
    auto cell = [&](int c) { return c < 0 ? std::string() : cells[c]; };
    const std::string key = cell(col_split) + '\x1f' + cell(col_user) + '\x1f' + cell(col_session) + '\x1f' +
                            cell(col_gesture) + '\x1f' + cell(col_rep);
    auto it = index.find(key);
    if (it == index.end()) {
      labelled_recording r;
      r.keys = {{"split", cell(col_split)},
                {"user", cell(col_user)},
                {"session", cell(col_session)},
                {"gesture", cell(col_gesture)},
                {"repetition", cell(col_rep)}};
      r.gesture = cell(col_gesture);
      if (r.gesture.empty())
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": empty gesture");
      parse_double(cell(col_rep), r.repetition);
      it = index.emplace(key, file.recordings.size()).first;
      file.recordings.push_back(std::move(r));
    }
    motion_frame f;
    if (!parse_double(cells[col_t], f.t))
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": t is not a number: \"" +
                               cells[col_t] + "\"");
    double q[4] = {not_a_number, not_a_number, not_a_number, not_a_number};
    for (const auto& [col, m] : channels) {
      double v = not_a_number;
      if (!parse_double(cells[col], v) && !cells[col].empty() && cells[col] != "NaN" && cells[col] != "nan")
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + header[col] +
                                 " is not a number: \"" + cells[col] + "\"");
      v *= m.factor;
      switch (m.target) {
        case column_map::accel:
          f.accel[m.axis] = v;
          break;
        case column_map::gyro:
          f.gyro[m.axis] = v;
          break;
        case column_map::mag:
          f.mag[m.axis] = v;
          break;
        case column_map::quat:
          q[m.axis] = v;
          break;
        case column_map::extra:
          f.extra.push_back(v);
          break;
      }
    }
    if (file.has_quaternion && !std::isnan(q[0])) f.euler = euler_of(q);
    auto& frames = file.recordings[it->second].frames;
    if (!frames.empty() && f.t < frames.back().t)
      throw std::runtime_error(path + ":" + std::to_string(line_no) +
                               ": t goes backwards within a recording");
    if (col_button >= 0) {
      double held = 0.0;
      if (!parse_double(cells[col_button], held) || !std::isfinite(held))
        throw std::runtime_error(path + ":" + std::to_string(line_no) + ": button is not a number: \"" +
                                 cells[col_button] + "\"");
      const uint32_t before = frames.empty() ? 0u : frames.back().buttons;
      f.buttons = held != 0.0 ? MAR_BUTTON_GESTURE : 0u;
      f.pressed = f.buttons & ~before;
      f.released = before & ~f.buttons;
    }
    frames.push_back(std::move(f));
  }
  if (file.recordings.empty()) throw std::runtime_error(path + ": no data rows");
  return file;
}

void write_labelled_csv(std::ostream& out, const labelled_file& file) {
  auto has_key = [&](const char* k) {
    return std::any_of(file.recordings.begin(), file.recordings.end(),
                       [&](const labelled_recording& r) { return !r.key(k).empty(); });
  };
  std::vector<std::string> keys;
  for (const char* k : {"split", "user", "session", "gesture", "repetition"})
    if (has_key(k) || std::string(k) == "user" || std::string(k) == "gesture" ||
        std::string(k) == "repetition")
      keys.emplace_back(k);
  std::string header;
  for (const auto& k : keys) header += k + ",";
  header += "t";
  if (file.has_accel) header += ",ax_ms2,ay_ms2,az_ms2";
  if (file.has_gyro) header += ",gx_rads,gy_rads,gz_rads";
  if (file.has_mag) header += ",mx_ut,my_ut,mz_ut";
  for (const auto& e : file.extra_names) header += "," + e;
  if (file.has_button) header += ",button";
  out << header << "\n";
  auto number = [](double v) { return std::isnan(v) ? std::string() : fmt::format("{:.9g}", v); };
  for (const auto& r : file.recordings)
    for (const auto& f : r.frames) {
      std::string row;
      for (const auto& k : keys) row += (k == "gesture" ? r.gesture : r.key(k)) + ",";
      row += fmt::format("{:.6f}", f.t);
      auto cell = [&](double v) {
        row += ',';
        row += number(v);
      };
      auto vec = [&](const vec3& v) {
        for (double x : v) cell(x);
      };
      if (file.has_accel) vec(f.accel);
      if (file.has_gyro) vec(f.gyro);
      if (file.has_mag) vec(f.mag);
      for (std::size_t k = 0; k < file.extra_names.size(); ++k)
        cell(k < f.extra.size() ? f.extra[k] : not_a_number);
      if (file.has_button) row += (f.buttons & MAR_BUTTON_GESTURE) ? ",1" : ",0";
      out << row << "\n";
    }
}

}  // namespace marionette::recognizer
