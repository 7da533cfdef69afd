// sink.recorder: records the pose stream of its pipeline to a file and serves it back, raw
// (NDJSON, the /ws messages) or as BVH for Blender and other BVH importers.
//
// REST (all on the pipeline thread, like process, so the stage needs no locks):
//   GET  /api/recordings/poses              the saved recordings and the one in progress
//   POST /api/recordings/poses {"name"}     start recording (409 while one is in progress)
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
      "records the pose stream to NDJSON and exports it as BVH",
      R"({"type": "object", "additionalProperties": false, "properties": {)"
      R"("dir": {"type": "string", "default": "", "description": "folder of the recordings; empty = the stage's data folder"},)"
      R"("record": {"type": "string", "default": "", "description": "start recording under this name at start-up (saved at stop or shutdown); empty = only on request"},)"
      R"("max_frames": {"type": "integer", "minimum": 1, "maximum": 10000000, "default": 60000, "description": "frames kept per recording; later ones are counted as dropped"},)"
      R"("bvh_fps": {"type": "number", "minimum": 0, "maximum": 1000, "default": 60, "description": "BVH frame rate (frames resampled); 0 = one BVH frame per recorded frame"},)"
      R"("bone_names": {"type": "object", "additionalProperties": {"type": "string", "minLength": 1}, "default": {}, "description": "BVH joint name per VRM bone name, e.g. {\"hips\": \"Hips\"}; others keep their VRM name"})"
      "}}",
      MAR_MASK(MAR_MSG_POSE),
      0};

  recorder_sink(sdk::host_ref host, const nlohmann::json& params);

  void start() override;
  mar_status process(const mar_message& message) override;
  void stop() override;

  const std::filesystem::path& dir() const { return dir_; }

 private:
  // A recording name is 1 to 64 of [A-Za-z0-9_-], so it is always a safe file name.
  static bool valid_name(std::string_view name);
  void begin(const std::string& name);
  // Saves the recording in progress; returns its summary.
  nlohmann::json finish();
  std::filesystem::path file_of(const std::string& name) const { return dir_ / (name + ".ndjson"); }
  nlohmann::json list() const;
  sdk::http_response serve_file(std::string_view file) const;
  // The export and the save run on the pipeline thread: see docs/outputs.md for what they cost.

  std::filesystem::path dir_;
  std::string record_at_start_;
  size_t max_frames_;
  bvh_export_settings bvh_;
  std::optional<std::string> name_;  // the recording in progress
  pose_recording current_;
  // The last saved recording, kept so its BVH export needs no reading back of the file.
  std::string last_name_;
  pose_recording last_;
  const mar_skeleton* skeleton_ = nullptr;  // the skeleton current_ was copied from
  uint64_t dropped_ = 0;
};

}  // namespace marionette::sinks
