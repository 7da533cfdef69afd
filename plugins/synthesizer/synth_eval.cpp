#include "synth_eval.hpp"

#include "motion_database.hpp"
#include "style_synthesis.hpp"

#include <fmt/format.h>

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

namespace marionette::synthesizer {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

// Orientation curves (roll, pitch, yaw, degrees, unwrapped) of the first recording of a gesture
// CSV: from qw,qx,qy,qz columns, or by integrating the gyroscope (gx,gy,gz in rad/s or _dps).
Eigen::MatrixXd gesture_orientation(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot open " + path);
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> header = split(line, ',');
  auto column = [&](std::initializer_list<const char*> names) {
    for (const char* n : names)
      for (size_t i = 0; i < header.size(); ++i)
        if (header[i] == n) return static_cast<int>(i);
    return -1;
  };
  const int qw = column({"qw"}), qx = column({"qx"}), qy = column({"qy"}), qz = column({"qz"});
  int g[3] = {column({"gx", "gx_rads"}), column({"gy", "gy_rads"}), column({"gz", "gz_rads"})};
  double gscale = 1.0;
  if (g[0] < 0) {
    g[0] = column({"gx_dps"}), g[1] = column({"gy_dps"}), g[2] = column({"gz_dps"});
    gscale = rad_per_deg;
  }
  const int t_col = column({"t"});
  const std::vector<int> key{column({"user"}), column({"session"}), column({"gesture"}),
                             column({"repetition"})};
  const bool has_q = qw >= 0 && qx >= 0 && qy >= 0 && qz >= 0;
  if (!has_q && (g[0] < 0 || g[1] < 0 || g[2] < 0 || t_col < 0))
    throw std::invalid_argument(path + ": needs qw,qx,qy,qz or t and gx,gy,gz columns");
  std::vector<vec3> euler;
  std::string first_key;
  quat q = quat::Identity();
  double last_t = 0.0;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> cells = split(line, ',');
    std::string k;
    for (int c : key) k += (c >= 0 && c < int(cells.size()) ? cells[c] : "") + "|";
    if (first_key.empty()) first_key = k;
    if (k != first_key) break;  // the first recording only
    auto num = [&](int c) {
      if (c < 0 || c >= int(cells.size()))
        throw std::invalid_argument(fmt::format("{}:{}: missing column", path, line_no));
      return std::stod(cells[c]);
    };
    if (has_q) {
      q = quat(num(qw), num(qx), num(qy), num(qz)).normalized();
    } else {
      const double t = num(t_col);
      const vec3 w(num(g[0]) * gscale, num(g[1]) * gscale, num(g[2]) * gscale);
      if (!euler.empty()) q = (q * from_rotation_vector(w * std::max(0.0, t - last_t))).normalized();
      last_t = t;
    }
    const Eigen::Matrix3d r = q.toRotationMatrix();  // ZYX: roll, pitch, yaw
    vec3 e(std::atan2(r(2, 1), r(2, 2)), std::asin(std::clamp(-r(2, 0), -1.0, 1.0)),
           std::atan2(r(1, 0), r(0, 0)));
    e *= deg_per_rad;
    if (!euler.empty())
      for (int i = 0; i < 3; ++i) e[i] += 360.0 * std::round((euler.back()[i] - e[i]) / 360.0);
    euler.push_back(e);
  }
  if (euler.size() < 4) throw std::invalid_argument(path + ": the first recording has fewer than 4 samples");
  Eigen::MatrixXd c(3, Eigen::Index(euler.size()));
  for (size_t i = 0; i < euler.size(); ++i) c.col(Eigen::Index(i)) = euler[i];
  return c;
}

}  // namespace

int run_synth_eval(const synth_eval_options& o, std::ostream& out, std::ostream& err) {
  try {
    if (o.clip.empty()) throw std::invalid_argument("--clip is required");
    if (!o.style.empty() && !o.gesture.empty())
      throw std::invalid_argument("give --style or --gesture, not both");
    synthesis_settings s;
    s.alpha = o.alpha;
    std::vector<std::string> joint_names = split(o.joints.empty() ? std::string("rightLeg") : o.joints, ',');
    if (!o.mapping_json.empty()) {
      const nlohmann::json m = nlohmann::json::parse(o.mapping_json, nullptr, false);
      if (!m.is_object()) throw std::invalid_argument("--mapping is not a JSON object");
      if (m.contains("joints")) joint_names = m.at("joints").get<std::vector<std::string>>();
      if (m.contains("alpha")) s.alpha = m.at("alpha").get<double>();
      if (m.contains("components")) s.components = m.at("components").get<int>();
      if (m.contains("operation") && !parse_operation(m.at("operation").get<std::string>(), s.operation))
        throw std::invalid_argument("--mapping: unknown operation");
    }
    if (!(s.alpha >= 0.0 && s.alpha <= 1.0)) throw std::invalid_argument("alpha must be within 0..1");
    std::string unknown;
    const auto bones = resolve_joints(joint_names, &unknown);
    if (!bones) throw std::invalid_argument("unknown joint or group '" + unknown + "'");

    const avatar_clip clip = retarget(load_bvh_file(o.clip), o.clip).clip;
    std::vector<const avatar_clip*> database{&clip};
    Eigen::MatrixXd style_curves;
    avatar_clip style_clip;
    bool has_style_clip = false;
    if (!o.style.empty()) {
      style_clip = retarget(load_bvh_file(o.style), o.style).clip;
      style_curves = joint_curves(style_clip, *bones);
      database.push_back(&style_clip);
      has_style_clip = true;
    } else if (!o.gesture.empty()) {
      style_curves = gesture_orientation(o.gesture);
    } else {  // the clip's own other side
      std::vector<int> mirrored;
      for (int b : *bones) mirrored.push_back(mirror_bone(b));
      style_curves = joint_curves(clip, mirrored);
    }
    const joint_limits limits = limits_from_clips(database);

    const auto t0 = std::chrono::steady_clock::now();
    const synthesis_result r = synthesize(clip, *bones, style_curves, limits, s);
    const double synth_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    synthesis_settings exact = s;
    exact.alpha = 1.0;
    exact.operation = edit_operation::blend;
    exact.ica.max_reconstruction_error = 0.0;
    exact.components = 64;
    const double reconstruction =
        max_rotation_difference_deg(clip, synthesize(clip, *bones, style_curves, limits, exact).motion);

    // The other input after alignment: the style clip stretched to the clip's duration, or (for
    // curves that are not a body motion) the clip with its components replaced by the style's.
    double other_jerk = 0.0;
    if (has_style_clip) {
      other_jerk = end_effector_rms_jerk(resample_clip(style_clip, int(clip.frames.size())));
    } else {
      synthesis_settings transfer = s;
      transfer.operation = edit_operation::transfer;
      other_jerk = end_effector_rms_jerk(synthesize(clip, *bones, style_curves, limits, transfer).motion);
    }
    const double jerk_ratio =
        end_effector_rms_jerk(r.motion) / std::max(end_effector_rms_jerk(clip), other_jerk);
    const auto contacts = detect_contacts(clip);
    const double source_sliding = foot_sliding(clip, contacts);
    const double sliding = foot_sliding(r.motion, contacts);
    const double sliding_ratio =
        source_sliding > 0.0 ? sliding / source_sliding : (sliding > 0.0 ? 1e9 : 1.0);
    const double frame_us = 1000.0 * synth_ms / double(clip.frames.size());

    nlohmann::json result{{"reconstruction_max_deg", reconstruction},
                          {"joint_limit_violations", r.limit_violations},
                          {"bone_length_change", bone_length_change(r.motion)},
                          {"jerk_ratio", jerk_ratio},
                          {"foot_sliding_ratio", sliding_ratio},
                          {"fit_ms", r.fit_ms},
                          {"frame_us", frame_us}};
    if (o.json) {
      out << result.dump() << "\n";
    } else {
      out << fmt::format("clip {} ({} frames), joints {}, alpha {}, {} clip / {} style components\n", o.clip,
                         clip.frames.size(), fmt::join(joint_names, ","), s.alpha, r.clip_model.components(),
                         r.style_model.components());
      for (const auto& [key, value] : result.items()) out << fmt::format("{:24} {}\n", key, value.dump());
    }
    return 0;
  } catch (const std::exception& e) {
    err << "synth-eval: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace marionette::synthesizer
