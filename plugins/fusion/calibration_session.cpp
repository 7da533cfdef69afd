#include "calibration_session.hpp"

#include <cmath>
#include <stdexcept>

namespace marionette::fusion {

using nlohmann::json;

std::optional<calibration_kind> parse_calibration_kind(std::string_view name) {
  if (name == "gyro") return calibration_kind::gyro;
  if (name == "mag") return calibration_kind::mag;
  if (name == "accel") return calibration_kind::accel;
  return std::nullopt;
}

const char* to_string(calibration_kind kind) {
  switch (kind) {
    case calibration_kind::gyro:
      return "gyro";
    case calibration_kind::mag:
      return "mag";
    case calibration_kind::accel:
      return "accel";
  }
  return "unknown";
}

bool calibration_session::start(calibration_kind kind, const json& options, double gravity) {
  if (running_) return false;
  for (const auto& [key, value] : options.items())
    if (!(kind == calibration_kind::gyro && key == "seconds"))
      throw std::invalid_argument("unknown option \"" + key + "\"");
  switch (kind) {
    case calibration_kind::gyro: {
      gyro_bias_calibration_settings s;
      if (options.contains("seconds")) {
        const json& v = options["seconds"];
        if (!v.is_number() || !(v.get<double>() >= 0.5 && v.get<double>() <= 60.0))
          throw std::invalid_argument("seconds: must be a number from 0.5 to 60");
        s.seconds = v.get<double>();
      }
      gyro_ = std::make_unique<gyro_bias_calibration>(s);
      break;
    }
    case calibration_kind::mag:
      mag_ = std::make_unique<mag_calibration>();
      break;
    case calibration_kind::accel: {
      accel_calibration_settings s;
      s.gravity = gravity;
      accel_ = std::make_unique<accel_calibration>(s);
      break;
    }
  }
  running_ = kind;
  return true;
}

json calibration_session::finish(calibration_kind kind, json result) {
  result["kind"] = to_string(kind);
  result["applied"] = false;
  last_[to_string(kind)] = result;
  running_.reset();
  return result;
}

std::optional<json> calibration_session::add(const mar_imu_sample& sample) {
  if (!running_) return std::nullopt;
  switch (*running_) {
    case calibration_kind::gyro: {
      const calibration_state s = gyro_->add(sample);
      if (s == calibration_state::done || s == calibration_state::failed)
        return finish(calibration_kind::gyro, gyro_->result().to_json());
      break;
    }
    case calibration_kind::mag:
      mag_->add(sample);
      if (mag_->coverage().fraction() >= mag_complete)
        return finish(calibration_kind::mag, mag_->finish().to_json());
      break;
    case calibration_kind::accel: {
      const calibration_state s = accel_->add(sample);
      if (s == calibration_state::done || s == calibration_state::failed)
        return finish(calibration_kind::accel, accel_->result().to_json());
      break;
    }
  }
  return std::nullopt;
}

std::optional<json> calibration_session::stop() {
  if (!running_) return std::nullopt;
  const calibration_kind kind = *running_;
  if (kind == calibration_kind::mag) return finish(kind, mag_->finish().to_json());
  running_.reset();
  return json{{"cancelled", to_string(kind)}};
}

void calibration_session::set_applied(calibration_kind kind, bool applied, const std::string& why) {
  json& r = last_[to_string(kind)];
  if (r.is_null()) return;
  r["applied"] = applied;
  if (!applied && !why.empty()) r["reason"] = why;
}

json calibration_session::procedure_json() const {
  if (!running_) return nullptr;
  json p = {{"kind", to_string(*running_)}};
  switch (*running_) {
    case calibration_kind::gyro:
      p["state"] = to_string(gyro_->state());
      p["progress"] = gyro_->progress();
      p["message"] =
          gyro_->state() == calibration_state::waiting_for_rest ? "hold the sensor still" : "keep it still";
      break;
    case calibration_kind::mag: {
      const json coverage = mag_->coverage().to_json();
      p["state"] = to_string(mag_->state());
      p["progress"] = mag_->progress();
      p["coverage"] = mag_->coverage().fraction();
      p["bins"] = coverage["counts"];
      p["bin_directions"] = coverage["directions"];
      p["samples"] = mag_->samples().size();
      p["message"] = "turn the sensor slowly through every orientation";
      break;
    }
    case calibration_kind::accel: {
      p["state"] = to_string(accel_->state());
      p["progress"] = accel_->progress();
      json poses = json::object();
      const auto missing = accel_->missing();
      for (const char* name : accel_pose_names)
        poses[name] = std::find(missing.begin(), missing.end(), name) == missing.end();
      p["poses"] = std::move(poses);
      p["message"] = "hold the sensor still with each face down in turn, a second each";
      break;
    }
  }
  return p;
}

json calibration_session::last_json() const { return last_; }

}  // namespace marionette::fusion
