// sensor.replay: plays a recorded file (csv incl. BROAD-style csv, json lines or binary) into the
// pipeline at real time, at a speed factor, or as fast as the pipeline takes it.
#pragma once

#include "sensor/source_stage.hpp"

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

namespace marionette::sensor {

// Reads every sample of a file (validated and counted like live input).
// format "auto" picks json for .json/.jsonl/.ndjson, binary for .bin, csv otherwise.
// Throws std::runtime_error naming the file when it cannot be read.
std::vector<mar_imu_sample> read_samples(const std::filesystem::path& file, const std::string& format,
                                         const parser_settings& settings, sample_receiver* drops = nullptr);

// How fast to play: factor 1 = real time; max = no waiting at all.
struct replay_rate {
  bool max = false;
  double factor = 1.0;
  // "realtime", "max" or a number > 0; throws sdk::bad_params naming `rate`.
  static replay_rate from_json(const nlohmann::json& value);
};

// Plays on its own thread from start() to stop() (or to the end of the file without `loop`).
// Samples keep the file's sensor time; with `loop`, each pass is shifted to follow the previous
// one, so time keeps increasing. host_t is the host time of emission. When the host's queue is
// full (emit returns MAR_DROPPED) the sample is retried, so "max" loses nothing.
class replay_source final : public source_stage {
 public:
  static constexpr sdk::stage_info info{
      "sensor.replay",
      MAR_KIND_SENSOR,
      "1.0.0",
      "IMU samples replayed from a file",
      R"({"type": "object", "additionalProperties": false, "required": ["file"], "properties": {)"
      R"("file": {"type": "string", "format": "path", "minLength": 1, "description": "recording to play: csv, BROAD csv, json lines or binary; relative to the config file"},)"
      R"("loop": {"type": "boolean", "default": false, "description": "start again at the end"},)"
      R"("rate": {"oneOf": [{"type": "string", "enum": ["realtime", "max"]}, {"type": "number", "exclusiveMinimum": 0}], "default": "realtime", "description": "realtime, a speed factor, or max"},)"
      R"("format": {"type": "string", "enum": ["auto", "csv", "json", "binary"], "default": "auto", "description": "file format; auto goes by the extension"},)"
      R"("gyro_range_dps": {"type": "number", "exclusiveMinimum": 0, "default": 2000},)"
      R"("accel_range_g": {"type": "number", "exclusiveMinimum": 0, "default": 16},)"
      R"("mag_range_ut": {"type": "number", "exclusiveMinimum": 0, "default": 4900},)"
      R"("max_line": {"type": "integer", "minimum": 16, "maximum": 65536, "default": 1024},)"
      R"("record": {"type": "string", "default": ""}}})",
      0,
      MAR_MASK(MAR_MSG_IMU)};

  replay_source(sdk::host_ref host, const nlohmann::json& params);
  ~replay_source() override;

  void start() override;
  void stop() override;

  // True once the last sample was emitted (never with loop).
  bool finished() const;

 private:
  void run();
  bool wait_until(std::chrono::steady_clock::time_point deadline);  // false when stopping
  bool emit_retrying(const mar_imu_sample& sample);

  std::filesystem::path file_;
  std::string format_;
  bool loop_;
  replay_rate rate_;
  std::vector<mar_imu_sample> samples_;
  bool spliced_ = false;  // parts of several recordings (MAR_IMU_OTHER_SENSOR inside)

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool finished_ = false;
  std::thread thread_;
};

}  // namespace marionette::sensor
