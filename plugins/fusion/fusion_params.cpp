#include "fusion_params.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <set>
#include <vector>

namespace marionette::fusion {

namespace {

using nlohmann::json;

enum class field_kind { number, boolean, vector3, matrix3x3, mode, paper_init };

// One parameter: where it lives, its constraints and how it lands in the settings. The schema and
// the parser are both built from this table, so they cannot disagree.
struct field {
  const char* group;  // "" for top level
  const char* name;
  field_kind kind;
  double default_value;
  double minimum;  // -inf when unbounded
  bool exclusive_minimum;
  double maximum;  // +inf when unbounded
  const char* description;
  std::function<void(fusion_settings&, const json&)> apply;
};

constexpr double inf = std::numeric_limits<double>::infinity();

vec3 to_vec3(const json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }
matrix3 to_matrix3(const json& v) {
  matrix3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[3 * i + j] = v[i][j].get<double>();
  return m;
}

#define NUM(GROUP, NAME, DEF, MIN, EXCL, MAX, DESC, EXPR)                                               \
  field {                                                                                               \
    GROUP, NAME, field_kind::number, DEF, MIN, EXCL, MAX, DESC, [](fusion_settings& s, const json& v) { \
      const double x = v.get<double>();                                                                 \
      EXPR;                                                                                             \
    }                                                                                                   \
  }
#define BOOL(GROUP, NAME, DEF, DESC, EXPR)                                                                 \
  field {                                                                                                  \
    GROUP, NAME, field_kind::boolean, DEF, -inf, false, inf, DESC, [](fusion_settings& s, const json& v) { \
      const bool x = v.get<bool>();                                                                        \
      EXPR;                                                                                                \
    }                                                                                                      \
  }

const std::vector<field>& fields() {
  static const std::vector<field> table = {
      field{"", "mode", field_kind::mode, 0, -inf, false, inf,
            "robust (default): heading-only magnetometer, inertial-frame accelerometer low-pass, bias "
            "estimation, disturbance rejection; paper: equations 1 to 10 as published",
            [](fusion_settings& s, const json& v) {
              s.mode = v.get<std::string>() == "paper" ? filter_mode::paper : filter_mode::robust;
            }},
      NUM("", "kp", 0.5, 0, false, inf, "paper mode: proportional gain K_p (eq 10)", s.paper.kp = x),
      NUM("", "ki", 0.0, 0, false, inf, "paper mode: integral gain K_i (eq 10)", s.paper.ki = x),
      field{"", "paper_init", field_kind::paper_init, 0, -inf, false, inf,
            "paper mode, first orientation: reference (the published reference run's construction, which "
            "the mode reproduces) or aligned (the orientation that explains the first sample)",
            [](fusion_settings& s, const json& v) {
              s.paper.init = v.get<std::string>() == "aligned" ? paper_init::aligned : paper_init::reference;
            }},
      BOOL("", "use_mag", 1, "use the magnetometer when samples carry one", s.use_mag = x),
      NUM("", "gravity_ms2", 9.81, 0, true, inf, "G of equation 12, m/s^2", s.gravity = x),
      NUM("", "tau_accel_s", 3.0, 0, true, inf,
          "robust: time constant of the inclination correction (acceleration low-pass in the inertial "
          "frame), s",
          s.robust.tau_accel = x),
      NUM("", "tau_mag_s", 9.0, 0, false, inf, "robust: time constant of the heading correction, s",
          s.robust.tau_mag = x),
      BOOL("bias", "at_rest", 1, "estimate the gyro bias at rest", s.robust.bias_at_rest = x),
      BOOL("bias", "in_motion", 1, "estimate the gyro bias in motion", s.robust.bias_in_motion = x),
      BOOL("bias", "persist", 1, "save the bias in the stage's data dir and restore it", s.persist_bias = x),
      NUM("bias", "sigma_init_dps", 0.5, 0, true, inf, "prior uncertainty of the bias, deg/s",
          s.robust.bias_sigma_init = x * deg_to_rad),
      NUM("bias", "forgetting_time_s", 100.0, 0, true, inf, "time for the uncertainty to regrow by 0.1 deg/s",
          s.robust.bias_forgetting_time = x),
      NUM("bias", "clip_dps", 2.0, 0, true, inf, "largest bias considered, deg/s",
          s.robust.bias_clip = x * deg_to_rad),
      NUM("bias", "sigma_motion_dps", 0.1, 0, true, inf, "noise of the bias measurement in motion, deg/s",
          s.robust.bias_sigma_motion = x * deg_to_rad),
      NUM("bias", "vertical_forgetting", 1e-4, 0, false, 1, "weight of the vertical axis in motion",
          s.robust.bias_vertical_forgetting = x),
      NUM("bias", "sigma_rest_dps", 0.03, 0, true, inf, "noise of the bias measurement at rest, deg/s",
          s.robust.bias_sigma_rest = x * deg_to_rad),
      NUM("rest", "min_time_s", 1.5, 0, false, inf, "stillness needed before rest is declared, s",
          s.robust.rest_min_time = x),
      NUM("rest", "filter_tau_s", 0.5, 0, true, inf, "low-pass time constant of the rest reference, s",
          s.robust.rest_filter_tau = x),
      NUM("rest", "gyro_threshold_dps", 2.0, 0, true, inf, "gyro deviation allowed at rest, deg/s",
          s.robust.rest_gyro_threshold = x * deg_to_rad),
      NUM("rest", "accel_threshold_ms2", 0.5, 0, true, inf, "accelerometer deviation allowed at rest, m/s^2",
          s.robust.rest_accel_threshold = x),
      BOOL("mag_rejection", "enabled", 1, "detect and reject magnetic disturbances",
           s.robust.mag_rejection = x),
      NUM("mag_rejection", "current_tau_s", 0.05, 0, true, inf, "low-pass of the measured norm and dip, s",
          s.robust.mag_current_tau = x),
      NUM("mag_rejection", "ref_tau_s", 20.0, 0, true, inf, "adaptation time of the reference, s",
          s.robust.mag_ref_tau = x),
      NUM("mag_rejection", "norm_threshold", 0.1, 0, true, inf,
          "relative norm deviation that is a disturbance", s.robust.mag_norm_threshold = x),
      NUM("mag_rejection", "dip_threshold_deg", 10.0, 0, true, 90, "dip deviation that is a disturbance, deg",
          s.robust.mag_dip_threshold = x * deg_to_rad),
      NUM("mag_rejection", "new_time_s", 20.0, 0, false, inf, "consistent field in motion to accept it, s",
          s.robust.mag_new_time = x),
      NUM("mag_rejection", "new_first_time_s", 5.0, 0, false, inf, "the same for the first reference, s",
          s.robust.mag_new_first_time = x),
      NUM("mag_rejection", "new_min_gyro_dps", 20.0, 0, false, inf,
          "rate that counts as motion for that, deg/s", s.robust.mag_new_min_gyro = x * deg_to_rad),
      NUM("mag_rejection", "min_undisturbed_time_s", 0.5, 0, false, inf,
          "agreement needed to end a disturbance, s", s.robust.mag_min_undisturbed_time = x),
      NUM("mag_rejection", "max_rejection_time_s", 60.0, 0, false, inf, "longest full rejection, s",
          s.robust.mag_max_rejection_time = x),
      NUM("mag_rejection", "rejection_factor", 2.0, 1, false, inf, "gain divisor after the longest rejection",
          s.robust.mag_rejection_factor = x),
      field{"calibration", "gyro_offset", field_kind::vector3, 0, -inf, false, inf, "gyro offset, rad/s",
            [](fusion_settings& s, const json& v) { s.preprocess.calibration.gyro_offset = to_vec3(v); }},
      field{"calibration", "gyro_temperature_coeff", field_kind::vector3, 0, -inf, false, inf,
            "gyro offset change per degree C, rad/s/C",
            [](fusion_settings& s,
               const json& v) { s.preprocess.calibration.gyro_temperature_coeff = to_vec3(v); }},
      NUM("calibration", "gyro_temperature_ref_c", 25.0, -inf, false, inf, "temperature of gyro_offset, C",
          s.preprocess.calibration.gyro_temperature_ref = x),
      field{"calibration", "accel_offset", field_kind::vector3, 0, -inf, false, inf,
            "accelerometer offset, m/s^2",
            [](fusion_settings& s, const json& v) { s.preprocess.calibration.accel_offset = to_vec3(v); }},
      field{"calibration", "accel_matrix", field_kind::matrix3x3, 1, -inf, false, inf,
            "accelerometer scale and misalignment, rows: a = M (raw - offset)",
            [](fusion_settings& s, const json& v) { s.preprocess.calibration.accel_matrix = to_matrix3(v); }},
      field{"calibration", "mag_offset", field_kind::vector3, 0, -inf, false, inf, "hard iron offset, uT",
            [](fusion_settings& s, const json& v) { s.preprocess.calibration.mag_offset = to_vec3(v); }},
      field{"calibration", "mag_matrix", field_kind::matrix3x3, 1, -inf, false, inf,
            "soft iron matrix, rows: m = M (raw - offset)",
            [](fusion_settings& s, const json& v) { s.preprocess.calibration.mag_matrix = to_matrix3(v); }},
      NUM("lowpass", "gyro_hz", 0.0, 0, false, inf, "gyro low-pass cut-off, Hz (0 = off)",
          s.preprocess.lowpass.gyro_hz = x),
      NUM("lowpass", "accel_hz", 0.0, 0, false, inf, "accelerometer low-pass cut-off, Hz (0 = off)",
          s.preprocess.lowpass.accel_hz = x),
      NUM("lowpass", "mag_hz", 0.0, 0, false, inf, "magnetometer low-pass cut-off, Hz (0 = off)",
          s.preprocess.lowpass.mag_hz = x),
  };
  return table;
}

#undef NUM
#undef BOOL

json default_of(const field& f) {
  switch (f.kind) {
    case field_kind::number:
      return f.default_value;
    case field_kind::boolean:
      return f.default_value != 0;
    case field_kind::vector3:
      return json::array({0.0, 0.0, 0.0});
    case field_kind::matrix3x3:
      return json::array({{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}});
    case field_kind::mode:
      return "robust";
    case field_kind::paper_init:
      return "reference";
  }
  return nullptr;
}

json schema_of(const field& f) {
  json s;
  switch (f.kind) {
    case field_kind::number:
      s["type"] = "number";
      if (std::isfinite(f.minimum)) s[f.exclusive_minimum ? "exclusiveMinimum" : "minimum"] = f.minimum;
      if (std::isfinite(f.maximum)) s["maximum"] = f.maximum;
      break;
    case field_kind::boolean:
      s["type"] = "boolean";
      break;
    case field_kind::vector3:
      s = {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}};
      break;
    case field_kind::matrix3x3:
      s = {{"type", "array"},
           {"items", {{"type", "array"}, {"items", {{"type", "number"}}}, {"minItems", 3}, {"maxItems", 3}}},
           {"minItems", 3},
           {"maxItems", 3}};
      break;
    case field_kind::mode:
      s = {{"type", "string"}, {"enum", {"robust", "paper"}}};
      break;
    case field_kind::paper_init:
      s = {{"type", "string"}, {"enum", {"reference", "aligned"}}};
      break;
  }
  s["default"] = default_of(f);
  s["description"] = f.description;
  return s;
}

std::string path_of(const field& f) { return *f.group ? std::string(f.group) + "." + f.name : f.name; }

void check(const field& f, const json& v) {
  const std::string path = path_of(f);
  auto number = [&](const json& x, const std::string& where) {
    if (!x.is_number()) throw params_error(where + ": must be a number");
    const double d = x.get<double>();
    if (!std::isfinite(d)) throw params_error(where + ": must be finite");
    return d;
  };
  switch (f.kind) {
    case field_kind::number: {
      const double d = number(v, path);
      if (f.exclusive_minimum ? !(d > f.minimum) : !(d >= f.minimum))
        throw params_error(path + ": must be " + (f.exclusive_minimum ? "> " : ">= ") +
                           json(f.minimum).dump());
      if (!(d <= f.maximum)) throw params_error(path + ": must be <= " + json(f.maximum).dump());
      break;
    }
    case field_kind::boolean:
      if (!v.is_boolean()) throw params_error(path + ": must be a boolean");
      break;
    case field_kind::vector3:
      if (!v.is_array() || v.size() != 3) throw params_error(path + ": must be an array of 3 numbers");
      for (std::size_t i = 0; i < 3; ++i) number(v[i], path + "[" + std::to_string(i) + "]");
      break;
    case field_kind::matrix3x3:
      if (!v.is_array() || v.size() != 3) throw params_error(path + ": must be 3 rows of 3 numbers");
      for (std::size_t i = 0; i < 3; ++i) {
        if (!v[i].is_array() || v[i].size() != 3) throw params_error(path + ": must be 3 rows of 3 numbers");
        for (std::size_t j = 0; j < 3; ++j)
          number(v[i][j], path + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
      break;
    case field_kind::mode:
      if (!v.is_string() || (v != "robust" && v != "paper"))
        throw params_error(path + ": must be robust or paper");
      break;
    case field_kind::paper_init:
      if (!v.is_string() || (v != "reference" && v != "aligned"))
        throw params_error(path + ": must be reference or aligned");
      break;
  }
}

double determinant(const matrix3& a) {
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
         a[2] * (a[3] * a[7] - a[4] * a[6]);
}

}  // namespace

const char* fusion_params_schema() {
  static const std::string text = [] {
    json root = {{"type", "object"}, {"additionalProperties", false}, {"properties", json::object()}};
    for (const field& f : fields()) {
      if (!*f.group) {
        root["properties"][f.name] = schema_of(f);
        continue;
      }
      json& group = root["properties"][f.group];
      if (group.is_null())
        group = {{"type", "object"},
                 {"additionalProperties", false},
                 {"default", json::object()},
                 {"properties", json::object()}};
      group["properties"][f.name] = schema_of(f);
    }
    return root.dump();
  }();
  return text.c_str();
}

fusion_settings parse_fusion_params(const json& params) {
  if (!params.is_object()) throw params_error("params: must be an object");
  std::set<std::string> top_known, groups;
  for (const field& f : fields()) (*f.group ? groups : top_known).insert(*f.group ? f.group : f.name);
  for (const auto& [key, value] : params.items()) {
    if (top_known.count(key)) continue;
    if (!groups.count(key)) throw params_error(key + ": unknown parameter");
    if (!value.is_object()) throw params_error(key + ": must be an object");
    for (const auto& [sub, ignored] : value.items()) {
      bool found = false;
      for (const field& f : fields()) found = found || (key == f.group && sub == f.name);
      if (!found) throw params_error(key + "." + sub + ": unknown parameter");
    }
  }
  fusion_settings settings;
  for (const field& f : fields()) {
    const json* v = nullptr;
    if (!*f.group) {
      if (params.contains(f.name)) v = &params[f.name];
    } else if (params.contains(f.group) && params[f.group].contains(f.name)) {
      v = &params[f.group][f.name];
    }
    if (v == nullptr) {
      f.apply(settings, default_of(f));  // the table is the one source of the defaults
      continue;
    }
    check(f, *v);
    f.apply(settings, *v);
  }
  const calibration_settings& c = settings.preprocess.calibration;
  if (std::abs(determinant(c.accel_matrix)) < 1e-12)
    throw params_error("calibration.accel_matrix: must be invertible");
  if (std::abs(determinant(c.mag_matrix)) < 1e-12)
    throw params_error("calibration.mag_matrix: must be invertible");
  return settings;
}

}  // namespace marionette::fusion
