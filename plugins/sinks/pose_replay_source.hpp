// sensor.pose_replay: plays a pose recording (the NDJSON of sink.recorder, or any /ws capture of
// that shape) back into its pipeline as pose frames, at the recorded timing divided by a rate
// factor, so /ws clients, sink.vmc and sink.mqtt receive it as if it were live. The frames keep
// their recorded seq and t. Its skeleton is the recording's (marionette.skeleton/1), so a
// pipeline needs no synthesizer: [sensor.pose_replay] alone is one.
//
// REST (on the pipeline thread):
//   GET  /api/replays/poses                 the recording, the replay's state and settings
//   POST /api/replays/poses/start {"rate"?, "loop"?}   play from the first frame (restarts)
//   POST /api/replays/poses/stop            stop playing
// Counters "replayed" (frames emitted), "passes" (passes completed); gauge "playing".
// Thread-safety: one playback thread emits (an [any-thread] host call); the REST handlers and the
// thread share the settings under mutex_.
#pragma once

#include "sinks/pose_recording.hpp"

#include <marionette/sdk.hpp>

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace marionette::sinks {

class pose_replay_source final : public sdk::stage {
 public:
  static constexpr sdk::stage_info info{
      "sensor.pose_replay",
      MAR_KIND_SENSOR,
      "1.0.0",
      "plays a pose recording (NDJSON) back as pose frames at its recorded timing",
      R"({"type": "object", "additionalProperties": false, "required": ["file"], "properties": {)"
      R"("file": {"type": "string", "format": "path", "minLength": 1, "description": "the NDJSON pose recording; relative to the config file"},)"
      R"("rate": {"type": "number", "exclusiveMinimum": 0, "maximum": 1000, "default": 1, "description": "playback speed: 2 plays twice as fast as recorded"},)"
      R"("loop": {"type": "boolean", "default": false, "description": "start again after the last frame"},)"
      R"("autostart": {"type": "boolean", "default": true, "description": "play at start-up; false = only on POST /api/replays/poses/start"})"
      "}}",
      0,
      MAR_MASK(MAR_MSG_POSE)};

  pose_replay_source(sdk::host_ref host, const nlohmann::json& params);
  ~pose_replay_source() override;

  void start() override;
  void stop() override;
  const void* extension(std::string_view id) const override;

  const mar_skeleton& skeleton() const { return skeleton_; }

 private:
  void run();
  // Plays one pass from the first frame; false when stopped or restarted on the way.
  bool play_pass(std::unique_lock<std::mutex>& lock, uint64_t generation, double rate);
  void emit_frame(const recorded_frame& frame);
  nlohmann::json describe() const;  // under mutex_

  std::string file_;
  pose_recording recording_;
  std::vector<mar_bone> bones_;  // names point into recording_
  mar_skeleton skeleton_{};
  mar_skeleton_extension skeleton_ext_{};

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  double rate_;
  bool loop_;
  bool autostart_;
  bool playing_ = false;
  bool quit_ = false;
  uint64_t generation_ = 0;  // bumped by every start and stop, so a pass in progress notices
  uint64_t played_ = 0;      // frames emitted in the current (or last) pass
  uint64_t passes_ = 0;
  std::thread thread_;
};

}  // namespace marionette::sinks
