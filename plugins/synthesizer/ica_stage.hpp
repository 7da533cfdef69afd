// The synthesizer.ica stage: turns recognized gestures and the live hand motion into avatar pose
// frames. On a `recognized` event the mapped clip plays with the style synthesized from the
// gesture's own orientation curves (eq 23), modulated by the variation features (also live from
// `partial` events); between gestures the avatar returns smoothly to its idle pose; puppetry
// mappings drive joint groups from the hand orientation. A pose frame leaves for every motion
// sample and on the idle tick. Serves clips, mappings and the skeleton over REST.
// Thread-safety: every function runs on the pipeline thread (constructor on the main thread).
#pragma once

#include "mappings.hpp"
#include "motion_database.hpp"
#include "pose_player.hpp"
#include "puppet_reference.hpp"

#include <marionette/sdk.hpp>

#include <deque>
#include <nlohmann/json.hpp>
#include <optional>

namespace marionette::synthesizer {

class ica_stage final : public sdk::stage {
 public:
  static constexpr const char* schema = R"({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "clips_dir": {"type": "string", "format": "path", "default": "", "description": "folder of BVH clips loaded at start, relative to the config file; empty = none, import them over REST"},
    "initial_mappings": {"type": "string", "format": "path", "default": "", "description": "mappings file that seeds a data dir with no mappings yet, relative to the config file; empty = start empty"},
    "idle_clip": {"type": "string", "default": "", "description": "clip looped as the idle motion; empty = a relaxed standing pose"},
    "tick_interval": {"type": "number", "default": 0.0166667, "minimum": 0.001, "maximum": 1},
    "idle_after": {"type": "number", "default": 0.1, "minimum": 0, "maximum": 10, "description": "seconds without motion before the idle tick emits frames"},
    "return_time": {"type": "number", "default": 0.5, "minimum": 0.01, "maximum": 10},
    "blend_in_time": {"type": "number", "default": 0.15, "minimum": 0, "maximum": 5},
    "history": {"type": "number", "default": 10, "minimum": 1, "maximum": 120, "description": "seconds of hand motion kept for the gesture's components"},
    "reset_blend": {"type": "number", "default": 0.3, "minimum": 0, "maximum": 5, "description": "seconds over which a pose reset moves puppetry to its new reference"}
  }
})";
  static constexpr sdk::stage_info info{
      "synthesizer.ica",
      MAR_KIND_SYNTHESIZER,
      "0.1.0",
      "gesture-driven avatar motion: clips, mappings, FastICA style synthesis",
      schema,
      MAR_MASK(MAR_MSG_MOTION) | MAR_MASK(MAR_MSG_GESTURE),
      MAR_MASK(MAR_MSG_POSE)};

  ica_stage(sdk::host_ref host, const nlohmann::json& params);

  mar_status process(const mar_message& message) override;
  void tick(double now) override;
  double tick_interval() const override { return tick_interval_; }
  const void* extension(std::string_view id) const override;

  const motion_database& database() const { return database_; }
  const pose_player& player() const { return player_; }

 private:
  void on_motion(const mar_motion_sample& s);
  void on_gesture(const mar_gesture_event& e);
  void emit_pose(double t);
  bool reset_pose(reset_mode mode, const char* why);  // false before the first motion sample
  void add_routes();
  Eigen::MatrixXd gesture_curves(double start_t, double end_t) const;

  motion_database database_;
  mapping_store mappings_;
  pose_player player_;
  double tick_interval_;
  double idle_after_;
  double history_s_;
  std::string idle_clip_;

  struct hand_sample {
    double t;
    quat q;
    vec3 euler;
  };
  std::deque<hand_sample> history_;
  puppet_reference puppet_reference_;  // hand orientation that puppetry measures from
  double last_t_ = 0.0;
  double last_motion_host_ = -1.0;  // host time of the last motion sample (-1: none yet)
  double last_motion_t_ = 0.0;      // and its sensor time
  double last_tick_host_ = -1.0;
  uint64_t seq_ = 0;
  std::array<std::array<double, 4>, bone_count> rotations_{};
};

}  // namespace marionette::synthesizer
