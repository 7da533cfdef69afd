// The fusion.complementary stage: takes each MAR_MSG_IMU sample through the fusion engine and
// emits one MAR_MSG_MOTION. In robust mode the gyro bias is saved under the stage's data dir
// (when a rest ends and at stop) and restored at creation. Offers marionette.state/1, and the
// calibration procedures over REST (/api/calibration): a finished one is applied at once, without
// losing the orientation, and kept with the host's save_params in the runtime overlay.
// [pipeline-thread] for messages; no locks needed (the host runs one message at a time).
#pragma once

#include <marionette/sdk.hpp>

#include <filesystem>
#include <optional>
#include <string>

#include "calibration_session.hpp"
#include "fusion_engine.hpp"

namespace marionette::fusion {

// The schema text, as a constant the descriptor can point to (tests check that it equals the
// schema built from the parameter table, fusion_params_schema()).
extern const char complementary_params_schema[];

class complementary_stage final : public sdk::stage {
 public:
  static constexpr sdk::stage_info info{"fusion.complementary",
                                        MAR_KIND_FUSION,
                                        "1.0.0",
                                        "quaternion complementary filter (paper eq 1-12; robust mode by "
                                        "default): IMU samples to motion samples",
                                        complementary_params_schema,
                                        MAR_MASK(MAR_MSG_IMU),
                                        MAR_MASK(MAR_MSG_MOTION)};

  complementary_stage(sdk::host_ref host, const nlohmann::json& params);

  mar_status process(const mar_message& message) override;
  void stop() override;
  const void* extension(std::string_view id) const override;

  const fusion_engine& engine() const { return engine_; }
  // Where the bias is persisted ("" when persistence is off or there is no data dir).
  const std::filesystem::path& bias_file() const { return bias_file_; }
  // Writes the bias file now (no-op without one). Returns false and logs on failure.
  bool save_bias();
  std::string describe_state() const;

 private:
  void load_bias();
  void add_routes();
  // Puts a calibration's values into params.calibration, used from the next sample on, and has
  // the host keep them (on its writer thread: the samples never wait for the disk). A save that
  // fails puts the calibration in use back as it was. The reason when the values could not be
  // applied (nothing changed then).
  std::optional<std::string> apply_calibration(calibration_kind kind, const nlohmann::json& values);
  // [pipeline-thread] The host's answer about the save of `kind`'s calibration.
  void saved(calibration_kind kind, const std::string& failure, const nlohmann::json& before);
  // A finished procedure's result: applied when it succeeded.
  void finished(calibration_kind kind, const nlohmann::json& result);
  nlohmann::json calibration_json() const;

  nlohmann::json params_;  // as created, with the calibrations applied since
  fusion_engine engine_;
  calibration_session calibration_;
  std::filesystem::path bias_file_;
  double last_t_ = 0.0;
  bool have_t_ = false, was_at_rest_ = false, restored_ = false;
  uint64_t saves_ = 0;
  mar_state_extension state_ext_{};
};

}  // namespace marionette::fusion
