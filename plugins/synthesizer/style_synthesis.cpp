#include "style_synthesis.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace marionette::synthesizer {

const char* operation_name(edit_operation op) {
  switch (op) {
    case edit_operation::blend:
      return "blend";
    case edit_operation::add:
      return "add";
    case edit_operation::tune:
      return "tune";
    case edit_operation::transfer:
      return "transfer";
  }
  return "blend";
}

bool parse_operation(const std::string& t, edit_operation& op) {
  for (edit_operation o :
       {edit_operation::blend, edit_operation::add, edit_operation::tune, edit_operation::transfer})
    if (t == operation_name(o)) {
      op = o;
      return true;
    }
  return false;
}

Eigen::MatrixXd joint_curves(const avatar_clip& clip, const std::vector<int>& bones) {
  Eigen::MatrixXd m(3 * Eigen::Index(bones.size()), Eigen::Index(clip.frames.size()));
  for (size_t f = 0; f < clip.frames.size(); ++f)
    for (size_t i = 0; i < bones.size(); ++i)
      m.block<3, 1>(3 * Eigen::Index(i), Eigen::Index(f)) =
          rotation_vector(clip.frames[f].rotation[bones[i]]) * deg_per_rad;
  return m;
}

void set_joint_curves(avatar_clip& clip, const std::vector<int>& bones, const Eigen::MatrixXd& m) {
  for (size_t f = 0; f < clip.frames.size(); ++f)
    for (size_t i = 0; i < bones.size(); ++i)
      clip.frames[f].rotation[bones[i]] =
          from_rotation_vector(vec3(m.block<3, 1>(3 * Eigen::Index(i), Eigen::Index(f))) * rad_per_deg);
}

Eigen::MatrixXd align_in_time(const Eigen::MatrixXd& c, int frames, double speed) {
  const Eigen::Index n = c.cols();
  Eigen::MatrixXd out(c.rows(), frames);
  if (n == 0) return Eigen::MatrixXd::Zero(c.rows(), frames);
  for (int i = 0; i < frames; ++i) {
    const double u =
        std::min(double(n - 1), frames > 1 ? speed * double(i) * double(n - 1) / double(frames - 1) : 0.0);
    const Eigen::Index a = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(u)), n - 1);
    const double t = u - double(a);
    auto at = [&](Eigen::Index k) { return c.col(std::clamp<Eigen::Index>(k, 0, n - 1)); };
    // Catmull-Rom through p0..p3
    const Eigen::VectorXd p0 = at(a - 1), p1 = at(a), p2 = at(a + 1), p3 = at(a + 2);
    out.col(i) = 0.5 * (2.0 * p1 + (p2 - p0) * t + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * t * t +
                        (3.0 * p1 - p0 - 3.0 * p2 + p3) * t * t * t);
  }
  return out;
}

int count_limit_violations(const avatar_clip& clip, const std::vector<int>& bones, const joint_limits& l) {
  int count = 0;
  for (const avatar_frame& f : clip.frames)
    for (int b : bones) {
      const vec3 r = rotation_vector(f.rotation[b]) * deg_per_rad;
      for (int k = 0; k < 3; ++k) count += (r[k] < l.low[b][k] - 1e-9 || r[k] > l.high[b][k] + 1e-9) ? 1 : 0;
    }
  return count;
}

std::vector<double> contact_weights(const std::vector<bool>& contact, double frame_time, double ramp_s) {
  const int n = static_cast<int>(contact.size());
  std::vector<double> w(size_t(n), 0.0);
  std::vector<int> hard;
  for (int f = 0; f < n; ++f)
    if (contact[f] || (f + 1 < n && contact[f + 1])) w[f] = 1.0;  // the frame before a contact too
  const int ramp = std::max(1, static_cast<int>(std::lround(ramp_s / frame_time)));
  std::vector<double> out = w;
  for (int f = 0; f < n; ++f) {
    if (w[f] == 1.0) continue;
    int distance = ramp + 1;
    for (int d = 1; d <= ramp && distance > ramp; ++d)
      if ((f - d >= 0 && w[f - d] == 1.0) || (f + d < n && w[f + d] == 1.0)) distance = d;
    if (distance <= ramp) {
      const double x = 1.0 - double(distance) / double(ramp + 1);
      out[f] = x * x * x * (x * (6.0 * x - 15.0) + 10.0);  // smootherstep: C2 at both ends
    }
  }
  return out;
}

namespace {

// Standardised style component aligned to the clip (zero mean, unit variance, sign of c_1).
Eigen::RowVectorXd matched_component(const Eigen::RowVectorXd& c2, const Eigen::RowVectorXd& c1) {
  Eigen::RowVectorXd s = c2.array() - c2.mean();
  const double sd = std::sqrt(s.squaredNorm() / double(s.size()));
  if (sd < 1e-12) return Eigen::RowVectorXd::Zero(s.size());
  s /= sd;
  const Eigen::RowVectorXd z1 = c1.array() - c1.mean();
  if (s.dot(z1) < 0.0) s = -s;
  return s;
}

// The edit (eq 23 and its siblings) as a change of the curves: m' = m + delta.
Eigen::MatrixXd edit(const fastica_model& model, const Eigen::MatrixXd& c2_aligned,
                     const synthesis_settings& s) {
  const Eigen::Index k = std::min<Eigen::Index>(
      {Eigen::Index(std::max(s.components, 0)), model.components(), c2_aligned.rows()});
  const Eigen::Index frames = model.sources.cols();
  Eigen::MatrixXd delta = Eigen::MatrixXd::Zero(model.mixing.rows(), frames);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::RowVectorXd c1 = model.sources.row(i);
    const Eigen::RowVectorXd c2 = s.gain * matched_component(c2_aligned.row(i), c1);
    const Eigen::VectorXd pa1 = model.mixing.col(i);  // (PA)_1
    switch (s.operation) {
      case edit_operation::blend:  // (PA)_1 c_1 -> alpha (PA)_1 c_1 + (1 - alpha) (PA)_1 c_2
        delta += pa1 * ((1.0 - s.alpha) * (c2 - c1));
        break;
      case edit_operation::add:  // m + alpha (PA)_1 c_2
        delta += pa1 * (s.alpha * c2);
        break;
      case edit_operation::tune:  // the component's gain: (PA)_1 c_1 -> alpha gain (PA)_1 c_1
        delta += pa1 * ((s.alpha * s.gain - 1.0) * c1);
        break;
      case edit_operation::transfer:  // (PA)_1 c_1 -> (PA)_1 c_2
        delta += pa1 * (c2 - c1);
        break;
    }
  }
  return delta;
}

}  // namespace

synthesis_result synthesize(const avatar_clip& clip, const std::vector<int>& bones,
                            const Eigen::MatrixXd& style, const joint_limits& database_limits,
                            const synthesis_settings& s, double speed) {
  if (clip.frames.size() < 2) throw std::invalid_argument("the clip needs at least 2 frames");
  if (bones.empty()) throw std::invalid_argument("no candidate joints");
  if (style.cols() < 2 || style.rows() < 1) throw std::invalid_argument("the style needs at least 2 samples");
  synthesis_result r;
  const int frames = static_cast<int>(clip.frames.size());
  const Eigen::MatrixXd m = joint_curves(clip, bones);

  // Decompose (eq 21, 22) both motions.
  const auto t0 = std::chrono::steady_clock::now();
  r.clip_model = fit_fastica(m, s.ica);
  r.style_model = fit_fastica(style, s.ica);
  r.fit_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  // Align the style's components to the clip's time line, then edit (eq 23). The edit is a
  // change on top of m, so what PCA removed before the decomposition is kept as it was.
  const Eigen::MatrixXd c2 = align_in_time(r.style_model.sources, frames, speed);
  Eigen::MatrixXd edited = m + edit(r.clip_model, c2, s);

  // Post-process: DOF, then joint limits.
  joint_limits limits = database_limits;
  include_clip(limits, clip);
  for (size_t i = 0; i < bones.size(); ++i) {
    const int b = bones[i];
    const auto dof = bone_dof(b);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index row = 3 * Eigen::Index(i) + k;
      if (s.apply_dof && !dof[k]) edited.row(row) = m.row(row);
      for (int f = 0; f < frames; ++f) {
        double& v = edited(row, f);
        if (v < limits.low[b][k] || v > limits.high[b][k]) ++r.limit_violations_before;
        if (s.apply_limits)
          v = soft_limit(v, limits.seen_low[b][k], limits.seen_high[b][k], limits.low[b][k],
                         limits.high[b][k]);
      }
    }
  }
  r.motion = clip;
  set_joint_curves(r.motion, bones, edited);

  // Foot contacts: where the source had a foot planted, hips and that leg follow the source.
  if (s.keep_contacts) {
    const auto contacts = detect_contacts(clip, s.contacts);
    const int legs[2][4] = {{left_upper_leg, left_lower_leg, left_foot, left_toes},
                            {right_upper_leg, right_lower_leg, right_foot, right_toes}};
    std::array<std::vector<double>, 2> w;
    for (int side = 0; side < 2; ++side)
      w[side] = contact_weights(contacts[side], clip.frame_time, s.contact_ramp_s);
    for (int f = 0; f < frames; ++f) {
      avatar_frame& out = r.motion.frames[f];
      const avatar_frame& src = clip.frames[f];
      const double any = std::max(w[0][f], w[1][f]);
      if (any > 0.0) out.rotation[hips] = out.rotation[hips].slerp(any, src.rotation[hips]);
      for (int side = 0; side < 2; ++side)
        if (w[side][f] > 0.0)
          for (int b : legs[side]) out.rotation[b] = out.rotation[b].slerp(w[side][f], src.rotation[b]);
    }
  }
  make_sign_continuous(r.motion);
  r.limit_violations = count_limit_violations(r.motion, bones, limits);
  return r;
}

}  // namespace marionette::synthesizer
