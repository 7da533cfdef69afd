#include "ws/encode.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

namespace marionette::ws {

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
    else if (name == "sensor")
      topics |= topic_bit(topic::sensor);
    else if (!name.empty()) {
      error = fmt::format("unknown topic \"{}\" (known: pose, gesture, motion, imu, sensor)", name);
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
  add(topic::sensor, "sensor");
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
  nlohmann::json message = stream_json::skeleton_message(skeleton, pipeline);
  nlohmann::json topic_list = nlohmann::json::array();
  for (const auto& [t, name] :
       {std::pair{topic::pose, "pose"}, std::pair{topic::gesture, "gesture"},
        std::pair{topic::motion, "motion"}, std::pair{topic::imu, "imu"}, std::pair{topic::sensor, "sensor"}})
    if (topics & topic_bit(t)) topic_list.push_back(name);
  message["topics"] = std::move(topic_list);
  return message.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string pose_encoder::encode(const mar_pose_frame& f) {
  std::string out;
  out.reserve(64 + 48 * f.bone_count);
  writer_.put(out, f, stream_json::precision::compact);
  return out;
}

std::string encode_gesture(const mar_gesture_event& e) {
  std::string out;
  stream_json::put_gesture(out, e);
  return out;
}

std::string encode_motion(const mar_motion_sample& m) {
  std::string out;
  stream_json::put_motion(out, m, stream_json::precision::compact);
  return out;
}

std::string encode_imu(const mar_imu_sample& s) {
  std::string out;
  stream_json::put_imu(out, s, stream_json::precision::compact);
  return out;
}

}  // namespace marionette::ws
