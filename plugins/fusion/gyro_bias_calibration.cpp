#include "gyro_bias_calibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "calibration_json.hpp"

namespace marionette::fusion {

gyro_bias_calibration::gyro_bias_calibration(const gyro_bias_calibration_settings& settings)
    : settings_(settings), rest_(settings.rest) {}

void gyro_bias_calibration::restart() {
  if (n_ > 0) ++result_.restarts;
  collected_ = 0.0;
  first_ = sum_ = sum_sq_ = {};
  temperature_sum_ = 0.0;
  n_ = temperature_n_ = 0;
}

calibration_state gyro_bias_calibration::add(const mar_imu_sample& s) {
  if (state_ == calibration_state::done || state_ == calibration_state::failed) return state_;
  const double dt = rest_.update(s);
  elapsed_ += dt;
  longest_ = std::max(longest_, rest_.still_time());
  if (!rest_.at_rest()) {
    restart();
    state_ = calibration_state::waiting_for_rest;
  } else {
    const vec3 g{s.gyro[0], s.gyro[1], s.gyro[2]};
    if (n_ == 0)
      first_ = g;
    else
      collected_ += dt;
    const vec3 d = g - first_;
    sum_ = sum_ + d;
    for (int i = 0; i < 3; ++i) sum_sq_[i] += d[i] * d[i];
    ++n_;
    if ((s.flags & MAR_IMU_HAS_TEMPERATURE) != 0 && std::isfinite(s.temperature)) {
      temperature_sum_ += s.temperature;
      ++temperature_n_;
    }
    state_ = calibration_state::collecting;
    if (collected_ >= settings_.seconds) {
      finish();
      return state_;
    }
  }
  if (settings_.timeout > 0.0 && elapsed_ >= settings_.timeout) {
    state_ = calibration_state::failed;
    result_.ok = false;
    result_.reason =
        fmt::format("no {:g} s of stillness within {:g} s (the longest still stretch was {:.1f} s)",
                    settings_.seconds, settings_.timeout, longest_);
  }
  return state_;
}

void gyro_bias_calibration::finish() {
  const double n = static_cast<double>(n_);
  gyro_bias_result& r = result_;
  for (int i = 0; i < 3; ++i) {
    const double mean_d = sum_[i] / n;
    r.offset[i] = first_[i] + mean_d;
    const double var = n > 1 ? std::max(0.0, (sum_sq_[i] - n * mean_d * mean_d) / (n - 1.0)) : 0.0;
    r.noise_sd[i] = std::sqrt(var);
  }
  r.temperature_c = temperature_n_ > 0 ? temperature_sum_ / static_cast<double>(temperature_n_)
                                       : std::numeric_limits<double>::quiet_NaN();
  r.seconds = collected_;
  r.samples = n_;
  r.ok = true;
  r.reason.clear();
  state_ = calibration_state::done;
}

double gyro_bias_calibration::progress() const {
  if (state_ == calibration_state::done) return 1.0;
  return settings_.seconds > 0.0 ? std::clamp(collected_ / settings_.seconds, 0.0, 1.0) : 0.0;
}

void gyro_bias_calibration::reset() {
  rest_.reset();
  state_ = calibration_state::waiting_for_rest;
  result_ = {};
  elapsed_ = collected_ = longest_ = 0.0;
  n_ = 0;
  restart();
}

nlohmann::json gyro_bias_result::to_json() const {
  nlohmann::json j = {{"ok", ok}, {"reason", reason}};
  if (ok) {
    j["calibration"] = {{"gyro_offset", vec3_json(offset)}};
    if (std::isfinite(temperature_c)) j["calibration"]["gyro_temperature_ref_c"] = temperature_c;
  }
  j["quality"] = {{"noise_sd", vec3_json(noise_sd)},
                  {"temperature_c", number_json(temperature_c)},
                  {"seconds", seconds},
                  {"samples", samples},
                  {"restarts", restarts}};
  return j;
}

}  // namespace marionette::fusion
