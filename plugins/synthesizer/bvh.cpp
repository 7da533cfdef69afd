#include "bvh.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace marionette::synthesizer {

bvh_error::bvh_error(int line, const std::string& message)
    : std::runtime_error(line > 0 ? fmt::format("line {}: {}", line, message) : message), line_(line) {}

int bvh_motion::find(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

// Splits the text into whitespace-separated tokens, tracking the line of each (CR is whitespace).
class tokenizer {
 public:
  explicit tokenizer(std::string_view text) : text_(text) {}

  bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  int line() const { return line_; }

  std::string_view next(const char* what) {
    skip_space();
    if (pos_ >= text_.size())
      throw bvh_error(line_, fmt::format("unexpected end of file, expected {}", what));
    const size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  void expect(std::string_view word) {
    const std::string_view got = next(std::string(word).c_str());
    if (got != word) throw bvh_error(line_, fmt::format("expected '{}', got '{}'", word, got));
  }
  double number(const char* what) {
    const std::string_view token = next(what);
    double value = 0.0;
    const char* first = token.data();
    const char* last = token.data() + token.size();
    if (*first == '+') ++first;
    const auto [ptr, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || ptr != last || !std::isfinite(value))
      throw bvh_error(line_, fmt::format("expected a number for {}, got '{}'", what, token));
    // Far beyond any motion capture's centimetres or degrees, and far enough from overflow that
    // retargeting's products of offsets and rotations stay finite.
    if (std::fabs(value) > 1e7)
      throw bvh_error(line_, fmt::format("{} {} is out of range (at most 1e7 in magnitude)", what, token));
    return value;
  }
  // The rest of the current line, trimmed (for joint names with spaces and "Frame Time:").
  std::string_view rest_of_line() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t')) ++pos_;
    const size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
    std::string_view s = text_.substr(start, pos_ - start);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
    return s;
  }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

bvh_channel parse_channel(tokenizer& in) {
  const std::string_view t = in.next("a channel name");
  std::string lower(t);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "xposition") return bvh_channel::x_position;
  if (lower == "yposition") return bvh_channel::y_position;
  if (lower == "zposition") return bvh_channel::z_position;
  if (lower == "xrotation") return bvh_channel::x_rotation;
  if (lower == "yrotation") return bvh_channel::y_rotation;
  if (lower == "zrotation") return bvh_channel::z_rotation;
  throw bvh_error(in.line(), fmt::format("unknown channel '{}'", t));
}

void parse_joint(tokenizer& in, bvh_motion& m, int parent, int depth) {
  if (depth > 256) throw bvh_error(in.line(), "hierarchy nested too deeply");
  bvh_joint joint;
  joint.parent = parent;
  joint.name = std::string(in.rest_of_line());
  if (joint.name.empty()) throw bvh_error(in.line(), "joint without a name");
  if (m.find(joint.name) >= 0)
    throw bvh_error(in.line(), fmt::format("duplicate joint name '{}'", joint.name));
  in.expect("{");
  in.expect("OFFSET");
  for (int i = 0; i < 3; ++i) joint.offset[i] = in.number("OFFSET");
  const std::string_view kw = in.next("CHANNELS");
  if (kw != "CHANNELS") throw bvh_error(in.line(), fmt::format("expected 'CHANNELS', got '{}'", kw));
  const double count = in.number("the channel count");
  if (count < 0 || count > 6 || count != std::floor(count))
    throw bvh_error(in.line(), fmt::format("channel count must be 0 to 6, got {}", count));
  for (int i = 0; i < static_cast<int>(count); ++i) joint.channels.push_back(parse_channel(in));
  joint.first_channel = m.channel_count;
  m.channel_count += static_cast<int>(joint.channels.size());
  const int index = static_cast<int>(m.joints.size());
  m.joints.push_back(std::move(joint));
  for (;;) {
    const std::string_view t = in.next("'JOINT', 'End Site' or '}'");
    if (t == "}") return;
    if (t == "JOINT") {
      parse_joint(in, m, index, depth + 1);
    } else if (t == "End") {
      in.expect("Site");
      in.expect("{");
      in.expect("OFFSET");
      vec3 end;
      for (int i = 0; i < 3; ++i) end[i] = in.number("End Site OFFSET");
      in.expect("}");
      m.joints[index].has_end_site = true;
      m.joints[index].end_site = end;
    } else {
      throw bvh_error(in.line(), fmt::format("expected 'JOINT', 'End Site' or '}}', got '{}'", t));
    }
  }
}

bool is_rotation(bvh_channel c) { return c >= bvh_channel::x_rotation; }

void unwrap(bvh_motion& m) {
  for (const bvh_joint& j : m.joints) {
    for (size_t k = 0; k < j.channels.size(); ++k) {
      if (!is_rotation(j.channels[k])) continue;
      const int c = j.first_channel + static_cast<int>(k);
      for (int f = 1; f < m.frame_count; ++f) {
        const double previous = m.value(f - 1, c);  // already unwrapped
        const double raw = m.value(f, c);
        if (std::abs(raw - previous) > 180.0)
          m.value(f, c) = raw + 360.0 * std::round((previous - raw) / 360.0);
      }
    }
  }
}

}  // namespace

bvh_motion parse_bvh(std::string_view text, const bvh_load_settings& settings) {
  tokenizer in(text);
  bvh_motion m;
  in.expect("HIERARCHY");
  in.expect("ROOT");
  parse_joint(in, m, -1, 0);
  const std::string_view after = in.next("'MOTION'");
  if (after == "ROOT") throw bvh_error(in.line(), "more than one ROOT is not supported");
  if (after != "MOTION") throw bvh_error(in.line(), fmt::format("expected 'MOTION', got '{}'", after));
  in.expect("Frames:");
  const double frames = in.number("Frames");
  if (frames < 0 || frames != std::floor(frames) || frames > 10'000'000)
    throw bvh_error(in.line(), fmt::format("bad frame count {}", frames));
  in.expect("Frame");
  in.expect("Time:");
  m.frame_time = in.number("Frame Time");
  if (!(m.frame_time > 0.0)) throw bvh_error(in.line(), "Frame Time must be positive");
  m.frame_count = static_cast<int>(frames);
  // Values are appended as read (a header may claim more frames than the file holds).
  const size_t expected = size_t(m.frame_count) * size_t(m.channel_count);
  m.values.reserve(std::min<size_t>(expected, size_t(1) << 20));
  for (size_t i = 0; i < expected; ++i) {
    if (in.at_end())
      throw bvh_error(in.line(), fmt::format("file ends in frame {} of {} (channel {} of {})",
                                             i / size_t(m.channel_count) + 1, m.frame_count,
                                             i % size_t(m.channel_count) + 1, m.channel_count));
    m.values.push_back(in.number("a channel value"));
  }
  if (!in.at_end()) {
    in.next("");
    throw bvh_error(in.line(),
                    fmt::format("more values than {} frames of {} channels", m.frame_count, m.channel_count));
  }
  if (settings.unwrap_rotations) unwrap(m);
  return m;
}

bvh_motion load_bvh_file(const std::string& path, const bvh_load_settings& settings) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw bvh_error(0, fmt::format("cannot open {}", path));
  std::ostringstream text;
  text << file.rdbuf();
  return parse_bvh(text.str(), settings);
}

namespace {
const char* channel_name(bvh_channel c) {
  switch (c) {
    case bvh_channel::x_position:
      return "Xposition";
    case bvh_channel::y_position:
      return "Yposition";
    case bvh_channel::z_position:
      return "Zposition";
    case bvh_channel::x_rotation:
      return "Xrotation";
    case bvh_channel::y_rotation:
      return "Yrotation";
    case bvh_channel::z_rotation:
      return "Zrotation";
  }
  return "";
}

void write_joint(const bvh_motion& m, int index, int depth, std::string& out) {
  const bvh_joint& j = m.joints[index];
  const std::string pad(size_t(depth), '\t');
  out += fmt::format("{}{} {}\n{}{{\n", pad, j.parent < 0 ? "ROOT" : "JOINT", j.name, pad);
  out += fmt::format("{}\tOFFSET {:.10g} {:.10g} {:.10g}\n", pad, j.offset.x(), j.offset.y(), j.offset.z());
  out += fmt::format("{}\tCHANNELS {}", pad, j.channels.size());
  for (bvh_channel c : j.channels) out += fmt::format(" {}", channel_name(c));
  out += "\n";
  bool has_child = false;
  for (size_t k = 0; k < m.joints.size(); ++k)
    if (m.joints[k].parent == index) {
      has_child = true;
      write_joint(m, static_cast<int>(k), depth + 1, out);
    }
  if (j.has_end_site || !has_child) {
    const vec3 e = j.has_end_site ? j.end_site : vec3::Zero();
    out += fmt::format("{}\tEnd Site\n{}\t{{\n{}\t\tOFFSET {:.10g} {:.10g} {:.10g}\n{}\t}}\n", pad, pad, pad,
                       e.x(), e.y(), e.z(), pad);
  }
  out += pad + "}\n";
}
}  // namespace

std::string write_bvh(const bvh_motion& m) {
  std::string out = "HIERARCHY\n";
  if (!m.joints.empty()) write_joint(m, 0, 0, out);
  out += fmt::format("MOTION\nFrames: {}\nFrame Time: {:.10g}\n", m.frame_count, m.frame_time);
  for (int f = 0; f < m.frame_count; ++f) {
    for (int c = 0; c < m.channel_count; ++c) {
      if (c > 0) out += ' ';
      out += fmt::format("{:.10g}", m.value(f, c));
    }
    out += '\n';
  }
  return out;
}

quat bvh_local_rotation(const bvh_motion& m, int joint, int frame) {
  const bvh_joint& j = m.joints[joint];
  quat q = quat::Identity();
  for (size_t k = 0; k < j.channels.size(); ++k) {
    const bvh_channel c = j.channels[k];
    if (!is_rotation(c)) continue;
    const int axis = static_cast<int>(c) - static_cast<int>(bvh_channel::x_rotation);
    q = q * axis_rotation(axis, m.value(frame, j.first_channel + static_cast<int>(k)) * rad_per_deg);
  }
  return q;
}

vec3 bvh_local_translation(const bvh_motion& m, int joint, int frame, const fk_settings& settings) {
  const bvh_joint& j = m.joints[joint];
  const bool is_root = j.parent < 0;
  const bool replace = joint == settings.motion_root && !is_root;
  const bool add = is_root || settings.non_root_positions;
  vec3 channel = vec3::Zero();
  bool any = false;
  for (size_t k = 0; k < j.channels.size(); ++k) {
    const bvh_channel c = j.channels[k];
    if (is_rotation(c)) continue;
    channel[static_cast<int>(c)] = m.value(frame, j.first_channel + static_cast<int>(k));
    any = true;
  }
  if (replace && any) return channel;
  return add ? vec3(j.offset + channel) : j.offset;
}

bvh_pose bvh_forward_kinematics(const bvh_motion& m, int frame, const fk_settings& settings) {
  bvh_pose pose;
  pose.rotation.resize(m.joints.size());
  pose.position.resize(m.joints.size());
  for (size_t i = 0; i < m.joints.size(); ++i) {
    const int p = m.joints[i].parent;
    const int j = static_cast<int>(i);
    const quat local = bvh_local_rotation(m, j, frame);
    const vec3 t = bvh_local_translation(m, j, frame, settings);
    if (p < 0) {
      pose.rotation[i] = local;
      pose.position[i] = t;
    } else {
      pose.position[i] = pose.position[p] + pose.rotation[p] * t;
      pose.rotation[i] = pose.rotation[p] * local;
    }
  }
  return pose;
}

}  // namespace marionette::synthesizer
