// The live calibration procedures of one fusion stage (GET/POST /api/calibration...): at most one
// runs at a time, fed the stage's raw samples; gyro and accelerometer finish by themselves (so
// many still seconds, six poses held), the magnetometer when the sphere is covered or when asked.
// Each finished one's result is kept per kind for the page. Not thread-safe: the stage's thread.
#pragma once

#include <marionette/plugin.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "accel_calibration.hpp"
#include "gyro_bias_calibration.hpp"
#include "mag_calibration.hpp"

namespace marionette::fusion {

enum class calibration_kind { gyro, mag, accel };
std::optional<calibration_kind> parse_calibration_kind(std::string_view name);
const char* to_string(calibration_kind kind);

class calibration_session {
 public:
  // The mag procedure fits by itself once this fraction of the sphere's bins hold a reading.
  static constexpr double mag_complete = 0.9;

  // Starts `kind`; options: {"seconds": N} (gyro: still time to average). `gravity` (m/s^2) is
  // what the accelerometer's poses are scaled to: the fusion's own G, so gravity removal after
  // the calibration leaves nothing. false when one runs. Throws std::invalid_argument for bad
  // options.
  bool start(calibration_kind kind, const nlohmann::json& options, double gravity);
  bool running() const { return running_.has_value(); }
  // One raw sample. When the running procedure finishes with it, its result (see result_json()).
  std::optional<nlohmann::json> add(const mar_imu_sample& sample);
  // Finishes the running one now: the mag procedure fits what it has, the others are cancelled
  // ({"cancelled": kind}). nullopt when none runs.
  std::optional<nlohmann::json> stop();
  // Marks the kept result of `kind` as applied (or why not), for GET /api/calibration.
  void set_applied(calibration_kind kind, bool applied, const std::string& why = {});

  // {"kind", "state", "progress", "message", ...}: coverage, bins and bin_directions (mag), poses
  // (accel); null when none runs.
  nlohmann::json procedure_json() const;
  // {"gyro": result or null, "mag": ..., "accel": ...}.
  nlohmann::json last_json() const;

 private:
  nlohmann::json finish(calibration_kind kind, nlohmann::json result);

  std::optional<calibration_kind> running_;
  std::unique_ptr<gyro_bias_calibration> gyro_;
  std::unique_ptr<mag_calibration> mag_;
  std::unique_ptr<accel_calibration> accel_;
  nlohmann::json last_ = {{"gyro", nullptr}, {"mag", nullptr}, {"accel", nullptr}};
};

}  // namespace marionette::fusion
