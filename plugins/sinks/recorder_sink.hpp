// sink.recorder: records what its pipeline produces (poses by default; sensor samples, motion
// and gesture events on request) to a file and serves it back, raw (NDJSON, the /ws messages,
// one per line with its "type") or its poses as BVH for Blender and other BVH importers.
//
// REST (all on the pipeline thread, like process, so the stage needs no locks):
//   GET  /api/recordings/poses              the saved recordings and the one in progress
//   POST /api/recordings/poses {"name", "topics"?}  start recording (409 while one is in
//                                           progress); topics: of pose, gesture, motion, imu
//   POST /api/recordings/poses/stop         stop and save <dir>/<name>.ndjson atomically
//   GET  /api/recordings/poses/{name}.ndjson | {name}.bvh
// Counters: "recorded" (frames), "dropped" with reason "max_frames"; gauge "recording".
#pragma once

#include "sinks/pose_bvh.hpp"
#include "sinks/pose_recording.hpp"

#include <marionette/sdk.hpp>

#include <filesystem>
#include <optional>
#include <string>

namespace marionette::sinks {

class recorder_sink final : public sdk::stage {
 public:
  static constexpr sdk::stage_info info{
      "sink.recorder",
      MAR_KIND_SINK,
      "1.0.0",
      "records poses (and samples, motion, gestures) to NDJSON and exports the poses as BVH",
      R"({"type": "object", "additionalProperties": false, "properties": {)"
      R"("dir": {"type": "string", "format": "path", "default": "", "description": "folder of the recordings, relative to the config file; empty = the stage's data folder"},)"
      R"("record": {"type": "string", "default": "", "description": "start recording under this name at start-up (saved at stop or shutdown); empty = only on request"},)"
      R"("topics": {"type": "array", "items": {"type": "string", "enum": ["pose", "gesture", "motion", "imu"]}, "minItems": 1, "default": ["pose"], "description": "the streams a recording holds unless the request names others: pose, gesture, motion, imu = sensor samples"},)"
      R"("max_frames": {"type": "integer", "minimum": 1, "maximum": 10000000, "default": 60000, "description": "messages (poses and others) kept per recording; later ones are counted as dropped"},)"
      R"("bvh_fps": {"type": "number", "minimum": 0, "maximum": 1000, "default": 60, "description": "BVH frame rate (frames resampled); 0 = one BVH frame per recorded frame"},)"
      R"("bone_names": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}, "default": {}, "description": "BVH joint name per VRM bone name, e.g. {\"hips\": \"Hips\"}; others keep their VRM name"})"
      "}}",
      MAR_MASK(MAR_MSG_POSE) | MAR_MASK(MAR_MSG_GESTURE) | MAR_MASK(MAR_MSG_MOTION) | MAR_MASK(MAR_MSG_IMU),
      0};

  recorder_sink(sdk::host_ref host, const nlohmann::json& params);

  void start() override;
  mar_status process(const mar_message& message) override;
  void stop() override;

  const std::filesystem::path& dir() const { return dir_; }

 private:
  // A recording name is 1 to 64 of [A-Za-z0-9_-], so it is always a safe file name.
  static bool valid_name(std::string_view name);
  // MAR_MASK() bits of the named topics; throws std::invalid_argument for an unknown one.
  static uint32_t topics_mask(const nlohmann::json& names);
  static nlohmann::json topics_json(uint32_t mask);
  void begin(const std::string& name, uint32_t topics);
  mar_status record_pose(const mar_pose_frame& frame);
  // The number of messages per topic in the recording in progress.
  nlohmann::json message_counts() const;
  // Saves the recording in progress; returns its summary.
  nlohmann::json finish();
  std::filesystem::path file_of(const std::string& name) const { return dir_ / (name + ".ndjson"); }
  nlohmann::json list() const;
  sdk::http_response serve_file(std::string_view file) const;
  // The export and the save run on the pipeline thread: see docs/outputs.md for what they cost.

  std::filesystem::path dir_;
  std::string record_at_start_;
  uint32_t default_topics_ = MAR_MASK(MAR_MSG_POSE);
  size_t max_frames_;
  bvh_export_settings bvh_;
  std::optional<std::string> name_;  // the recording in progress
  uint32_t topics_ = 0;              // what it holds, MAR_MASK() bits
  pose_recording current_;
  uint64_t gestures_ = 0, motions_ = 0, samples_ = 0;  // its lines per topic
  // The last saved recording, kept so its BVH export needs no reading back of the file.
  std::string last_name_;
  pose_recording last_;
  const mar_skeleton* skeleton_ = nullptr;  // the skeleton current_ was copied from
  uint64_t dropped_ = 0;
};

}  // namespace marionette::sinks
