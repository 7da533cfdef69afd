#include "complementary_stage.hpp"

#include <fmt/format.h>
#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "fusion_plugin.hpp"

namespace marionette::fusion {

namespace {

fusion_settings settings_from(const nlohmann::json& params) {
  try {
    return parse_fusion_params(params);
  } catch (const params_error& e) {
    throw sdk::bad_params(e.what());
  }
}

bool finite3(const double* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// Far beyond any sensor's range: such a reading is corrupt, and squaring it could overflow.
constexpr double max_gyro = 1e4;   // rad/s
constexpr double max_accel = 1e5;  // m/s^2
bool within(const double* v, double limit) {
  return std::abs(v[0]) <= limit && std::abs(v[1]) <= limit && std::abs(v[2]) <= limit;
}

size_t describe_thunk(const mar_stage* stage, char* buffer, size_t size) {
  const auto* box = static_cast<const sdk::detail::stage_box*>(stage->impl);
  const std::string text = static_cast<const complementary_stage&>(*box->object).describe_state();
  if (buffer != nullptr && size > 0) {
    const size_t n = std::min(size - 1, text.size());
    std::memcpy(buffer, text.data(), n);
    buffer[n] = '\0';
  }
  return text.size();
}

}  // namespace

complementary_stage::complementary_stage(sdk::host_ref host, const nlohmann::json& params)
    : stage(host), params_(params), engine_(settings_from(params)) {
  state_ext_.describe = &describe_thunk;
  add_routes();
  host.declare("dropped", {"non_finite", "out_of_range", "time_not_increasing"});
  host.declare("time_restarts");
  host.declare("discontinuities");
  if (engine_.robust() != nullptr && engine_.settings().persist_bias && !host.data_dir().empty()) {
    bias_file_ = std::filesystem::path(host.data_dir()) / "gyro_bias.json";
    load_bias();
  }
}

void complementary_stage::load_bias() {
  std::ifstream in(bias_file_);
  if (!in) return;  // nothing saved yet
  try {
    std::stringstream text;
    text << in.rdbuf();
    const nlohmann::json j = sdk::parse_json(text.str());
    const auto& b = j.at("bias_rads");
    const vec3 bias{b.at(0).get<double>(), b.at(1).get<double>(), b.at(2).get<double>()};
    const double sigma = j.at("sigma_rads").get<double>();
    if (!std::isfinite(bias[0] + bias[1] + bias[2] + sigma)) throw std::runtime_error("non-finite value");
    engine_.restore_gyro_bias(bias, sigma);
    restored_ = true;
    host().info(fmt::format("restored gyro bias [{:.5f}, {:.5f}, {:.5f}] rad/s from {}", bias[0], bias[1],
                            bias[2], bias_file_.string()));
  } catch (const std::exception& e) {
    host().warn("ignoring " + bias_file_.string() + ": " + e.what());
  }
}

bool complementary_stage::save_bias() {
  if (bias_file_.empty()) return true;
  const vec3 b = engine_.gyro_bias();
  const nlohmann::json j = {{"bias_rads", {b[0], b[1], b[2]}}, {"sigma_rads", engine_.gyro_bias_sigma()}};
  try {
    // Off the pipeline thread with a host of ABI 1.4 (at the end of a rest, between two samples).
    writer().write(bias_file_, j.dump() + "\n", [this] {
      host().warn("cannot save the gyro bias to " + bias_file_.string() + " (the daemon's log says why)");
    });
    ++saves_;
    return true;
  } catch (const std::exception& e) {
    host().warn(std::string("cannot save the gyro bias: ") + e.what());
    return false;
  }
}

mar_status complementary_stage::process(const mar_message& message) {
  if (message.type != MAR_MSG_IMU || message.as.imu == nullptr) return MAR_UNSUPPORTED;
  const mar_imu_sample& in = *message.as.imu;
  if (!std::isfinite(in.t) || !finite3(in.gyro) || !finite3(in.accel)) {
    host().count("dropped", "non_finite");
    return MAR_DROPPED;
  }
  if (!within(in.gyro, max_gyro) || !within(in.accel, max_accel)) {
    host().count("dropped", "out_of_range");
    return MAR_DROPPED;
  }
  if (have_t_ && in.t == last_t_) {
    host().count("dropped", "time_not_increasing");
    return MAR_DROPPED;
  }
  if (have_t_ && in.t < last_t_) {
    // The sensor stage passes an earlier time only when it took up its clock again after a jump
    // (sample_checker's resync): a new timeline, not a sample to drop for good.
    engine_.restart_clock();
    host().count("time_restarts");
  }
  const bool discontinuity = (in.flags & MAR_IMU_DISCONTINUITY) != 0;
  if (discontinuity) {
    // A new stream: the orientation starts again from this sample; the gyro bias belongs to the
    // sensor and is kept, unless the stream may come from another sensor.
    engine_.reset(/*keep_gyro_bias=*/(in.flags & MAR_IMU_OTHER_SENSOR) == 0);
    host().count("discontinuities");
  }
  last_t_ = in.t;
  have_t_ = true;
  if (calibration_.running())
    if (auto result = calibration_.add(in))
      finished(*parse_calibration_kind((*result)["kind"].get<std::string>()), *result);
  mar_motion_sample out{};
  engine_.process(in, out);
  if (discontinuity) out.flags |= MAR_MOTION_DISCONTINUITY;
  const bool rest = (out.flags & MAR_MOTION_REST) != 0;
  // A rest has just ended: its bias estimate is the best one we have; keep it across restarts.
  if (was_at_rest_ && !rest) save_bias();
  was_at_rest_ = rest;
  return host().emit(out);
}

void complementary_stage::stop() { save_bias(); }

std::optional<std::string> complementary_stage::apply_calibration(calibration_kind kind,
                                                                  const nlohmann::json& values) {
  const nlohmann::json patch = {{"calibration", values}};
  nlohmann::json next = params_;
  next.merge_patch(patch);
  fusion_settings settings;
  try {
    settings = parse_fusion_params(next);
  } catch (const params_error& e) {
    return e.what();
  }
  nlohmann::json before = params_;
  try {
    // A REST request that made the change is answered once it is kept (or undone).
    host().save_params_async(patch, [this, kind, before](mar_status status, const std::string& why) {
      saved(kind, status == MAR_OK ? std::string() : why.empty() ? "not saved" : why, before);
    });
  } catch (const sdk::error& e) {
    return e.what();
  }
  params_ = std::move(next);
  engine_.set_preprocess(settings.preprocess);
  return std::nullopt;
}

void complementary_stage::saved(calibration_kind kind, const std::string& failure,
                                const nlohmann::json& before) {
  if (failure.empty()) {
    host().info(fmt::format("{} calibration saved", to_string(kind)));
    return;
  }
  // Memory as the disk: the calibration in use goes back to the one that is kept.
  params_ = before;
  engine_.set_preprocess(parse_fusion_params(params_).preprocess);
  calibration_.set_applied(kind, false, "not saved: " + failure);
  host().warn(fmt::format("{} calibration not saved, so not applied: {}", to_string(kind), failure));
}

void complementary_stage::finished(calibration_kind kind, const nlohmann::json& result) {
  if (!result.value("ok", false) || !result.contains("calibration")) {
    host().info(fmt::format("{} calibration refused: {}", to_string(kind), result.value("reason", "")));
    return;
  }
  if (auto why = apply_calibration(kind, result["calibration"])) {
    calibration_.set_applied(kind, false, "not applied: " + *why);
    host().warn(fmt::format("{} calibration not applied: {}", to_string(kind), *why));
    return;
  }
  // The offset now removes what the filter's own bias estimate had learned.
  if (kind == calibration_kind::gyro) engine_.restore_gyro_bias({0, 0, 0}, engine_.gyro_bias_sigma());
  calibration_.set_applied(kind, true);
  host().info(fmt::format("{} calibration applied", to_string(kind)));
}

nlohmann::json complementary_stage::calibration_json() const {
  return {{"procedure", calibration_.procedure_json()},
          {"last", calibration_.last_json()},
          {"calibration", params_.value("calibration", nlohmann::json::object())}};
}

void complementary_stage::add_routes() {
  using sdk::http_error;
  using sdk::http_request;
  using sdk::http_response;
  sdk::rest_service& r = rest();
  r.add("GET", "/api/calibration", false,
        [this](const http_request&) { return http_response::json(calibration_json()); });
  // Before /api/calibration/{kind}, which would match "stop" too.
  r.add("POST", "/api/calibration/stop", true, [this](const http_request&) {
    auto result = calibration_.stop();
    if (!result) throw http_error(409, "no calibration running");
    if (result->contains("cancelled")) return http_response::json(*result);
    const auto kind = *parse_calibration_kind((*result)["kind"].get<std::string>());
    finished(kind, *result);
    return http_response::json({{"result", calibration_.last_json()[to_string(kind)]}});
  });
  r.add("POST", "/api/calibration/{kind}", true, [this](const http_request& q) {
    const auto kind = parse_calibration_kind(q.param("kind"));
    if (!kind) throw http_error(404, "no such calibration", "gyro, mag or accel");
    const nlohmann::json options = q.body.empty() ? nlohmann::json::object() : q.json_object();
    try {
      if (!calibration_.start(*kind, options, engine_.settings().gravity))
        throw http_error(409, "a calibration is running",
                         std::string(calibration_.procedure_json()["kind"].get<std::string>()));
    } catch (const std::invalid_argument& e) {
      throw http_error(422, "invalid options", e.what());
    }
    return http_response::json({{"procedure", calibration_.procedure_json()}}, 202);
  });
  r.add("DELETE", "/api/calibration/{kind}", true, [this](const http_request& q) {
    const auto kind = parse_calibration_kind(q.param("kind"));
    if (!kind) throw http_error(404, "no such calibration", "gyro, mag or accel");
    const nlohmann::json zero = {0.0, 0.0, 0.0};
    const nlohmann::json identity = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
    nlohmann::json values;
    switch (*kind) {
      case calibration_kind::gyro:
        values = {{"gyro_offset", zero}, {"gyro_temperature_coeff", zero}};
        break;
      case calibration_kind::mag:
        values = {{"mag_offset", zero}, {"mag_matrix", identity}};
        break;
      case calibration_kind::accel:
        values = {{"accel_offset", zero}, {"accel_matrix", identity}};
        break;
    }
    if (auto why = apply_calibration(*kind, values)) throw http_error(500, "calibration not saved", *why);
    return http_response::json({{"calibration", params_["calibration"]}});
  });
}

const void* complementary_stage::extension(std::string_view id) const {
  return id == MARIONETTE_EXT_STATE ? &state_ext_ : nullptr;
}

std::string complementary_stage::describe_state() const {
  const vec3 b = engine_.gyro_bias();
  nlohmann::json j = {{"mode", engine_.robust() ? "robust" : "paper"},
                      {"gyro_bias_rads", {b[0], b[1], b[2]}},
                      {"gyro_bias_sigma_rads", engine_.gyro_bias_sigma()},
                      {"samples", engine_.samples()},
                      {"restored", restored_},
                      {"saves", saves_}};
  j["file"] = bias_file_.empty() ? nlohmann::json(nullptr) : nlohmann::json(bias_file_.string());
  return j.dump();
}

}  // namespace marionette::fusion

MARIONETTE_DEFINE_PLUGIN(marionette_fusion_plugin_entry, "marionette-fusion", "1.0.0",
                         marionette::fusion::complementary_stage)
