#include "ws/encode.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>
#include <nlohmann/json.hpp>

namespace marionette::ws {

namespace {

// JSON has no NaN or infinity: unknown values travel as null.
void put_number(fmt::memory_buffer& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{}", v);
  else
    fmt::format_to(std::back_inserter(out), "null");
}
// Short form for rotations and positions: 6 significant digits keeps frames small.
void put_short(fmt::memory_buffer& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{:.6g}", v);
  else
    fmt::format_to(std::back_inserter(out), "null");
}
void put_vec3(fmt::memory_buffer& out, const double v[3]) {
  out.push_back('[');
  put_short(out, v[0]);
  out.push_back(',');
  put_short(out, v[1]);
  out.push_back(',');
  put_short(out, v[2]);
  out.push_back(']');
}
void put_string(fmt::memory_buffer& out, const char* s) {
  if (!s) {
    fmt::format_to(std::back_inserter(out), "null");
    return;
  }
  const std::string quoted = nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out.append(quoted.data(), quoted.data() + quoted.size());
}
void put_literal(fmt::memory_buffer& out, std::string_view s) { out.append(s.data(), s.data() + s.size()); }

}  // namespace

bool parse_topics(std::string_view text, unsigned& topics, std::string& error) {
  topics = 0;
  while (!text.empty()) {
    const size_t comma = text.find(',');
    const std::string_view name = text.substr(0, comma);
    if (name == "pose")
      topics |= topic_bit(topic::pose);
    else if (name == "gesture")
      topics |= topic_bit(topic::gesture);
    else if (name == "motion")
      topics |= topic_bit(topic::motion);
    else if (name == "imu")
      topics |= topic_bit(topic::imu);
    else if (!name.empty()) {
      error = fmt::format("unknown topic \"{}\" (known: pose, gesture, motion, imu)", name);
      return false;
    }
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  if (topics == 0) {
    error = "no topic given";
    return false;
  }
  return true;
}

std::string topics_to_string(unsigned topics) {
  std::string out;
  const auto add = [&](topic t, const char* name) {
    if (!(topics & topic_bit(t))) return;
    if (!out.empty()) out += ',';
    out += name;
  };
  add(topic::pose, "pose");
  add(topic::gesture, "gesture");
  add(topic::motion, "motion");
  add(topic::imu, "imu");
  return out;
}

bool parse_pose_encoding(std::string_view text, pose_encoding& encoding, std::string& error) {
  if (text == "json") {
    encoding = pose_encoding::json;
    return true;
  }
  if (text == "binary") {
    encoding = pose_encoding::binary;
    return true;
  }
  error = fmt::format("unknown encoding \"{}\" (known: json, binary)", text);
  return false;
}

std::string_view to_string(pose_encoding encoding) {
  return encoding == pose_encoding::binary ? "binary" : "json";
}

std::string encode_skeleton(const mar_skeleton* skeleton, std::string_view pipeline, unsigned topics) {
  nlohmann::json bones = nlohmann::json::array();
  if (skeleton) {
    for (uint32_t i = 0; i < skeleton->bone_count; ++i) {
      const mar_bone& b = skeleton->bones[i];
      bones.push_back({{"name", b.name ? b.name : ""},
                       {"parent", b.parent},
                       {"rest", {b.rest[0], b.rest[1], b.rest[2]}}});
    }
  }
  nlohmann::json topic_list = nlohmann::json::array();
  for (const char* name : {"pose", "gesture", "motion", "imu"})
    if (topics_to_string(topics).find(name) != std::string::npos) topic_list.push_back(name);
  return nlohmann::json{{"type", "skeleton"},         {"pipeline", pipeline},
                        {"bones", std::move(bones)},  {"topics", std::move(topic_list)},
                        {"quaternion_order", "xyzw"}, {"frame", "right-handed, +Y up, metres, facing +Z"}}
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string pose_encoder::encode(const mar_pose_frame& f) {
  if (f.skeleton != skeleton_) {
    skeleton_ = f.skeleton;
    keys_.clear();
    if (skeleton_) {
      for (uint32_t i = 0; i < skeleton_->bone_count; ++i) {
        fmt::memory_buffer key;
        put_string(key, skeleton_->bones[i].name ? skeleton_->bones[i].name : "");
        keys_.push_back(fmt::to_string(key) + ":[");
      }
    }
  }
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), R"({{"type":"pose","seq":{},"t":)", f.seq);
  put_number(out, f.t);
  put_literal(out, R"(,"root":)");
  put_vec3(out, f.root);
  put_literal(out, R"(,"q":{)");
  const uint32_t n = std::min<uint32_t>(f.bone_count, static_cast<uint32_t>(keys_.size()));
  for (uint32_t i = 0; i < n; ++i) {
    if (i) out.push_back(',');
    put_literal(out, keys_[i]);
    const double* q = f.rotations[i];  // w x y z inside; x y z w on the wire
    put_short(out, q[1]);
    out.push_back(',');
    put_short(out, q[2]);
    out.push_back(',');
    put_short(out, q[3]);
    out.push_back(',');
    put_short(out, q[0]);
    out.push_back(']');
  }
  put_literal(out, "}}");
  return fmt::to_string(out);
}

std::string_view to_string(mar_gesture_kind kind) {
  switch (kind) {
    case MAR_GESTURE_START:
      return "start";
    case MAR_GESTURE_END:
      return "end";
    case MAR_GESTURE_PARTIAL:
      return "partial";
    case MAR_GESTURE_RECOGNIZED:
      return "recognized";
    case MAR_GESTURE_REJECTED:
      return "rejected";
  }
  return "unknown";
}

std::string encode_gesture(const mar_gesture_event& e) {
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), R"({{"type":"gesture","event":"{}","t":)", to_string(e.kind));
  put_number(out, e.t);
  put_literal(out, R"(,"name":)");
  put_string(out, e.name);
  const auto field = [&](std::string_view key, double v) {
    out.push_back(',');
    out.push_back('"');
    put_literal(out, key);
    put_literal(out, "\":");
    put_number(out, v);
  };
  field("distance", e.distance);
  field("threshold", e.threshold);
  field("start_t", e.start_t);
  field("end_t", e.end_t);
  if (e.kind == MAR_GESTURE_PARTIAL) field("progress", e.progress);
  put_literal(out, R"(,"features":{)");
  put_literal(out, R"("speed":)");
  put_number(out, e.speed);
  put_literal(out, R"(,"duration":)");
  put_number(out, e.duration);
  put_literal(out, R"(,"amplitude":)");
  put_number(out, e.amplitude);
  put_literal(out, R"(,"orientation":)");
  put_vec3(out, e.orientation);
  fmt::format_to(std::back_inserter(out), R"(}},"sub_segments":{},"candidates":[)", e.sub_segments);
  for (uint32_t i = 0; i < e.candidate_count && e.candidates; ++i) {
    if (i) out.push_back(',');
    put_literal(out, R"({"name":)");
    put_string(out, e.candidates[i].name);
    put_literal(out, R"(,"distance":)");
    put_number(out, e.candidates[i].distance);
    put_literal(out, R"(,"threshold":)");
    put_number(out, e.candidates[i].threshold);
    out.push_back('}');
  }
  put_literal(out, "]}");
  return fmt::to_string(out);
}

std::string encode_motion(const mar_motion_sample& m) {
  fmt::memory_buffer out;
  put_literal(out, R"({"type":"motion","t":)");
  put_number(out, m.t);
  put_literal(out, R"(,"q":[)");  // x y z w, like poses
  put_short(out, m.q[1]);
  out.push_back(',');
  put_short(out, m.q[2]);
  out.push_back(',');
  put_short(out, m.q[3]);
  out.push_back(',');
  put_short(out, m.q[0]);
  put_literal(out, R"(],"euler":)");
  put_vec3(out, m.euler);
  put_literal(out, R"(,"linear_accel":)");
  put_vec3(out, m.linear_accel);
  put_literal(out, R"(,"gyro":)");
  put_vec3(out, m.imu.gyro);
  put_literal(out, R"(,"accel":)");
  put_vec3(out, m.imu.accel);
  put_literal(out, R"(,"gyro_bias":)");
  put_vec3(out, m.gyro_bias);
  fmt::format_to(std::back_inserter(out), R"(,"buttons":{},"rest":{},"mag_disturbed":{}}})", m.imu.buttons,
                 (m.flags & MAR_MOTION_REST) ? "true" : "false",
                 (m.flags & MAR_MOTION_MAG_DISTURBED) ? "true" : "false");
  return fmt::to_string(out);
}

std::string encode_imu(const mar_imu_sample& s) {
  fmt::memory_buffer out;
  put_literal(out, R"({"type":"imu","t":)");
  put_number(out, s.t);
  fmt::format_to(std::back_inserter(out), R"(,"seq":{},"gyro":)", s.seq);
  put_vec3(out, s.gyro);
  put_literal(out, R"(,"accel":)");
  put_vec3(out, s.accel);
  put_literal(out, R"(,"mag":)");
  put_vec3(out, s.mag);
  put_literal(out, R"(,"temperature":)");
  put_number(out, s.temperature);
  fmt::format_to(std::back_inserter(out), R"(,"buttons":{}}})", s.buttons);
  return fmt::to_string(out);
}

}  // namespace marionette::ws
