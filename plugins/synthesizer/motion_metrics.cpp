#include "motion_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace marionette::synthesizer {

std::array<std::vector<bool>, 2> detect_contacts(const avatar_clip& clip, const contact_settings& s) {
  std::array<std::vector<bool>, 2> out;
  const size_t n = clip.frames.size();
  std::vector<std::array<vec3, bone_count>> p(n);
  double floor = std::numeric_limits<double>::infinity();
  for (size_t f = 0; f < n; ++f) {
    p[f] = avatar_positions(clip.frames[f]);
    floor = std::min({floor, p[f][left_toes].y(), p[f][right_toes].y()});
  }
  const int toes[2] = {left_toes, right_toes};
  for (int side = 0; side < 2; ++side) {
    out[side].assign(n, false);
    for (size_t f = 0; f < n; ++f) {
      const vec3& now = p[f][toes[side]];
      const vec3& other = p[f == 0 ? std::min<size_t>(1, n - 1) : f - 1][toes[side]];
      const double dx = now.x() - other.x(), dz = now.z() - other.z();
      const double speed = std::sqrt(dx * dx + dz * dz) / clip.frame_time;
      out[side][f] = now.y() < floor + s.height && speed < s.speed;
    }
  }
  return out;
}

double foot_sliding(const avatar_clip& clip, const std::array<std::vector<bool>, 2>& contacts) {
  const int toes[2] = {left_toes, right_toes};
  double total = 0.0;
  int count = 0;
  std::array<vec3, bone_count> previous;
  for (size_t f = 0; f < clip.frames.size(); ++f) {
    const auto p = avatar_positions(clip.frames[f]);
    if (f > 0)
      for (int side = 0; side < 2; ++side)
        if (contacts[side][f] && contacts[side][f - 1]) {
          const vec3 d = p[toes[side]] - previous[toes[side]];
          total += std::hypot(d.x(), d.z());
          ++count;
        }
    previous = p;
  }
  return count ? total / count : 0.0;
}

double end_effector_rms_jerk(const avatar_clip& clip) {
  const int effectors[] = {head, left_hand, right_hand, left_toes, right_toes};
  const size_t n = clip.frames.size();
  if (n < 4) return 0.0;
  std::vector<std::array<vec3, bone_count>> p(n);
  for (size_t f = 0; f < n; ++f) p[f] = avatar_positions(clip.frames[f]);
  const double dt3 = clip.frame_time * clip.frame_time * clip.frame_time;
  double sum = 0.0;
  size_t count = 0;
  for (size_t f = 3; f < n; ++f)
    for (int e : effectors) {
      const vec3 j = (p[f][e] - 3.0 * p[f - 1][e] + 3.0 * p[f - 2][e] - p[f - 3][e]) / dt3;
      sum += j.squaredNorm();
      ++count;
    }
  return std::sqrt(sum / double(count));
}

double bone_length_change(const avatar_clip& clip) {
  double worst = 0.0;
  const auto& bones = avatar_bones();
  for (const avatar_frame& f : clip.frames) {
    const auto p = avatar_positions(f);
    for (int b = 1; b < bone_count; ++b)
      worst = std::max(worst, std::abs((p[b] - p[bones[b].parent]).norm() - bones[b].rest.norm()));
  }
  return worst;
}

double max_rotation_difference_deg(const avatar_clip& a, const avatar_clip& b) {
  double worst = 0.0;
  const size_t n = std::min(a.frames.size(), b.frames.size());
  for (size_t f = 0; f < n; ++f)
    for (int k = 0; k < bone_count; ++k)
      worst = std::max(worst, rotation_distance(a.frames[f].rotation[k], b.frames[f].rotation[k]));
  return worst * deg_per_rad;
}

avatar_clip resample_clip(const avatar_clip& clip, int frames) {
  avatar_clip out;
  out.name = clip.name;
  const int n = static_cast<int>(clip.frames.size());
  frames = std::max(frames, 2);
  out.frame_time = clip.duration() / double(frames - 1);
  out.frames.resize(size_t(frames));
  for (int i = 0; i < frames; ++i) {
    const double u = double(i) * double(n - 1) / double(frames - 1);
    const int a = std::min(static_cast<int>(std::floor(u)), n - 1);
    const int b = std::min(a + 1, n - 1);
    const double w = u - a;
    avatar_frame& f = out.frames[size_t(i)];
    f.root = (1.0 - w) * clip.frames[a].root + w * clip.frames[b].root;
    for (int k = 0; k < bone_count; ++k)
      f.rotation[k] = clip.frames[a].rotation[k].slerp(w, clip.frames[b].rotation[k]);
  }
  make_sign_continuous(out);
  return out;
}

}  // namespace marionette::synthesizer
