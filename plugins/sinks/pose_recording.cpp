#include "sinks/pose_recording.hpp"

#include <fmt/format.h>
#include <marionette/json_limits.hpp>
#include <marionette/stream_json.hpp>

#include <limits>
#include <nlohmann/json.hpp>

namespace marionette::sinks {

using nlohmann::json;

recording_error::recording_error(int line, const std::string& message)
    : std::runtime_error(fmt::format("line {}: {}", line, message)), line_(line) {}

void pose_recording::set_skeleton(const mar_skeleton& skeleton) {
  bones.clear();
  for (uint32_t i = 0; i < skeleton.bone_count; ++i) {
    const mar_bone& b = skeleton.bones[i];
    bones.push_back({b.name ? b.name : "", b.parent, {b.rest[0], b.rest[1], b.rest[2]}});
  }
}

void pose_recording::add(const mar_pose_frame& f) {
  recorded_frame r;
  r.seq = f.seq;
  r.t = f.t;
  r.root = {f.root[0], f.root[1], f.root[2]};
  r.rotations.assign(bones.size(), {1.0, 0.0, 0.0, 0.0});
  const size_t n = f.rotations ? std::min<size_t>(f.bone_count, bones.size()) : 0;
  for (size_t i = 0; i < n; ++i)
    r.rotations[i] = {f.rotations[i][0], f.rotations[i][1], f.rotations[i][2], f.rotations[i][3]};
  frames.push_back(std::move(r));
}

std::string to_ndjson(const pose_recording& rec) {
  std::string out;
  const bool skeleton_line = !rec.bones.empty() || !rec.frames.empty() || rec.lines.empty();
  json bones = json::array();
  for (const auto& b : rec.bones) bones.push_back({{"name", b.name}, {"parent", b.parent}, {"rest", b.rest}});
  if (skeleton_line) {
    out = json{{"type", "skeleton"},
               {"bones", std::move(bones)},
               {"quaternion_order", "xyzw"},
               {"frame", "right-handed, +Y up, metres, facing +Z"}}
              .dump(-1, ' ', false, json::error_handler_t::replace);
    out += '\n';
  }
  // Pose lines are formatted directly (a JSON object per frame costs ten times more), at full
  // precision, so that a replay gives the poses back exactly.
  std::vector<std::string> keys;
  for (const auto& b : rec.bones) {
    keys.emplace_back();
    stream_json::put_string(keys.back(), b.name.c_str());
    keys.back() += ':';
  }
  size_t next_line = 0;
  const auto lines_before = [&](size_t frame) {
    for (; next_line < rec.lines.size() && rec.lines[next_line].before_frame <= frame; ++next_line) {
      out += rec.lines[next_line].text;
      out += '\n';
    }
  };
  for (size_t index = 0; index < rec.frames.size(); ++index) {
    lines_before(index);
    const recorded_frame& f = rec.frames[index];
    stream_json::put_pose(
        out, f.seq, f.t, f.root.data(), keys, f.rotations.size(),
        [&](size_t i) { return f.rotations[i].data(); }, stream_json::precision::exact);
    out += '\n';
  }
  lines_before(std::numeric_limits<size_t>::max());  // the lines after the last frame
  return out;
}

namespace {

std::array<double, 3> read_vec3(const json& j, int line, const char* what) {
  if (!j.is_array() || j.size() != 3)
    throw recording_error(line, fmt::format("{}: expected [x, y, z]", what));
  std::array<double, 3> v{};
  for (size_t k = 0; k < 3; ++k) {
    if (!j[k].is_number()) throw recording_error(line, fmt::format("{}: expected numbers", what));
    v[k] = j[k].get<double>();
  }
  return v;
}

}  // namespace

pose_recording parse_ndjson(std::string_view text, bool require_skeleton) {
  pose_recording rec;
  bool have_skeleton = false;
  int line_no = 0;
  while (!text.empty()) {
    const size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    const json j = sdk::parse_json_or_discarded(line);
    if (j.is_discarded() || !j.is_object()) throw recording_error(line_no, "not a JSON object");
    const std::string type = j.value("type", "");
    if (type == "skeleton") {
      if (!j.contains("bones") || !j["bones"].is_array())
        throw recording_error(line_no, "skeleton without bones");
      rec.bones.clear();
      for (const auto& b : j["bones"]) {
        if (!b.is_object() || !b.contains("name") || !b["name"].is_string())
          throw recording_error(line_no, "a bone needs a name");
        const int parent = b.value("parent", -1);
        if (parent >= static_cast<int>(rec.bones.size()))
          throw recording_error(
              line_no, fmt::format("bone {}: its parent must come first", sdk::describe_json(b["name"])));
        rec.bones.push_back(
            {b["name"].get<std::string>(), parent, read_vec3(b.value("rest", json()), line_no, "rest")});
      }
      have_skeleton = true;
    } else if (type == "pose") {
      if (!have_skeleton) throw recording_error(line_no, "a pose before the skeleton");
      recorded_frame f;
      f.seq = j.value("seq", uint64_t{0});
      if (!j.contains("t") || !j["t"].is_number()) throw recording_error(line_no, "t: expected a number");
      f.t = j["t"].get<double>();
      f.root = read_vec3(j.value("root", json()), line_no, "root");
      const json& q = j.contains("q") ? j["q"] : json();
      if (!q.is_object()) throw recording_error(line_no, "q: expected an object of bones");
      f.rotations.assign(rec.bones.size(), {1.0, 0.0, 0.0, 0.0});
      for (size_t i = 0; i < rec.bones.size(); ++i) {
        const auto it = q.find(rec.bones[i].name);
        if (it == q.end()) continue;
        if (!it->is_array() || it->size() != 4)
          throw recording_error(line_no, fmt::format("q.{}: expected [x, y, z, w]", rec.bones[i].name));
        for (const auto& v : *it)
          if (!v.is_number())
            throw recording_error(line_no, fmt::format("q.{}: expected numbers", rec.bones[i].name));
        f.rotations[i] = {(*it)[3].get<double>(), (*it)[0].get<double>(), (*it)[1].get<double>(),
                          (*it)[2].get<double>()};
      }
      rec.frames.push_back(std::move(f));
    } else {
      rec.lines.push_back({rec.frames.size(), std::string(line)});
    }
  }
  if (!have_skeleton && require_skeleton) throw recording_error(line_no, "no skeleton line");
  return rec;
}

}  // namespace marionette::sinks
