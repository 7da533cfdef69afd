// JSON encodings of the stream messages of DESIGN.md section 6 (the wire contract of /ws):
// skeleton, pose (quaternions x,y,z,w), gesture, motion and imu; poses may also travel binary
// (marionette/pose_codec.hpp). Encoders are called on the
// pipeline thread once per message; the text is then shared by every client.
#pragma once

#include <marionette/plugin.h>
#include <marionette/stream_json.hpp>

#include <string>
#include <string_view>

namespace marionette::ws {

// Stream topics a client may subscribe to with ?topics=a,b.
// sensor: the live sensor view (daemon/sensor_watch.hpp), once a second.
enum class topic : unsigned { pose = 1, gesture = 2, motion = 4, imu = 8, sensor = 16 };
constexpr unsigned topic_bit(topic t) { return static_cast<unsigned>(t); }
constexpr unsigned default_topics = topic_bit(topic::pose) | topic_bit(topic::gesture);
// Parses "pose,gesture"; returns false (and sets error) for an unknown name.
bool parse_topics(std::string_view text, unsigned& topics, std::string& error);
std::string topics_to_string(unsigned topics);

// How a client receives pose frames (?encoding=json|binary): JSON text messages, or binary
// messages in the MPOS layout of marionette/pose_codec.hpp. Every other message stays JSON text.
enum class pose_encoding { json, binary };
// Parses "json" or "binary"; returns false (and sets error) for anything else.
bool parse_pose_encoding(std::string_view text, pose_encoding& encoding, std::string& error);
std::string_view to_string(pose_encoding encoding);

std::string encode_skeleton(const mar_skeleton* skeleton, std::string_view pipeline, unsigned topics);

// The stream's messages in their compact JSON form (api/marionette/stream_json.hpp, shared with
// the sink plugins). Encodes pose frames; caches the bone keys of the last skeleton it saw.
// Not thread-safe: one per pipeline thread.
class pose_encoder {
 public:
  std::string encode(const mar_pose_frame& frame);

 private:
  stream_json::pose_writer writer_;
};

std::string encode_gesture(const mar_gesture_event& event);
std::string encode_motion(const mar_motion_sample& sample);
std::string encode_imu(const mar_imu_sample& sample);

}  // namespace marionette::ws
