#include "avatar_clip.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::synthesizer {

std::array<vec3, bone_count> avatar_positions(const avatar_frame& frame) {
  std::array<vec3, bone_count> p;
  std::array<quat, bone_count> world;
  const auto& bones = avatar_bones();
  for (int i = 0; i < bone_count; ++i) {
    const int parent = bones[i].parent;
    if (parent < 0) {
      p[i] = frame.root;
      world[i] = frame.rotation[i];
    } else {
      p[i] = p[parent] + world[parent] * bones[i].rest;
      world[i] = world[parent] * frame.rotation[i];
    }
  }
  return p;
}

void make_sign_continuous(avatar_clip& clip) {
  for (size_t f = 0; f < clip.frames.size(); ++f)
    for (int b = 0; b < bone_count; ++b) {
      quat& q = clip.frames[f].rotation[b];
      q.normalize();
      if (f == 0) {
        if (q.w() < 0) q = quat(-q.w(), -q.x(), -q.y(), -q.z());
      } else {
        q = same_hemisphere(q, clip.frames[f - 1].rotation[b]);
      }
    }
}

namespace {
// Angles (a, b, c) with q = Rz(a) * Rx(b) * Ry(c), radians; continuous near `previous`.
vec3 zxy_angles(const quat& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  // For R = Rz(a) Rx(b) Ry(c): r(2,1) = sin(b), r(0,1) = -sin(a) cos(b), r(1,1) = cos(a) cos(b),
  // r(2,0) = -cos(b) sin(c), r(2,2) = cos(b) cos(c).
  const double b = std::asin(std::clamp(r(2, 1), -1.0, 1.0));
  const double a = std::atan2(-r(0, 1), r(1, 1));
  const double c = std::atan2(-r(2, 0), r(2, 2));
  return {a, b, c};
}
}  // namespace

bvh_motion to_bvh(const avatar_clip& clip) {
  bvh_motion m;
  const auto& bones = avatar_bones();
  for (int i = 0; i < bone_count; ++i) {
    bvh_joint j;
    j.name = bones[i].name;
    j.parent = bones[i].parent;
    j.offset = i == hips ? vec3::Zero() : bones[i].rest;
    if (i == hips) j.channels = {bvh_channel::x_position, bvh_channel::y_position, bvh_channel::z_position};
    j.channels.insert(j.channels.end(),
                      {bvh_channel::z_rotation, bvh_channel::x_rotation, bvh_channel::y_rotation});
    j.first_channel = m.channel_count;
    m.channel_count += static_cast<int>(j.channels.size());
    if (bones[i].primary_child < 0) {
      j.has_end_site = true;
      j.end_site = i == head         ? vec3(0, 0.12, 0)
                   : i == left_hand  ? vec3(0.08, 0, 0)
                   : i == right_hand ? vec3(-0.08, 0, 0)
                                     : vec3(0, 0, 0.05);
    }
    m.joints.push_back(j);
  }
  m.frame_time = clip.frame_time;
  m.frame_count = static_cast<int>(clip.frames.size());
  m.values.resize(size_t(m.frame_count) * m.channel_count);
  for (int f = 0; f < m.frame_count; ++f) {
    const avatar_frame& fr = clip.frames[f];
    int c = 0;
    for (int i = 0; i < bone_count; ++i) {
      if (i == hips)
        for (int k = 0; k < 3; ++k) m.value(f, c++) = fr.root[k];
      const vec3 e = zxy_angles(fr.rotation[i]) * deg_per_rad;
      for (int k = 0; k < 3; ++k) {
        double v = e[k];
        if (f > 0) v += 360.0 * std::round((m.value(f - 1, c) - v) / 360.0);  // stay continuous
        m.value(f, c++) = v;
      }
    }
  }
  return m;
}

}  // namespace marionette::synthesizer

namespace marionette::synthesizer {
avatar_frame sample_clip(const avatar_clip& clip, double time) {
  const int n = static_cast<int>(clip.frames.size());
  if (n == 0) return {};
  const double u = std::clamp(time / clip.frame_time, 0.0, double(n - 1));
  const int a = std::min(static_cast<int>(u), n - 1), b = std::min(a + 1, n - 1);
  const double w = u - a;
  avatar_frame f;
  f.root = (1.0 - w) * clip.frames[a].root + w * clip.frames[b].root;
  for (int k = 0; k < bone_count; ++k)
    f.rotation[k] = clip.frames[a].rotation[k].slerp(w, clip.frames[b].rotation[k]);
  return f;
}
}  // namespace marionette::synthesizer
