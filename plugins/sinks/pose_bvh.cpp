#include "sinks/pose_bvh.hpp"

#include "bvh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace marionette::sinks {

namespace {

using synthesizer::quat;
using synthesizer::vec3;

quat quat_of(const std::array<double, 4>& r) { return quat(r[0], r[1], r[2], r[3]).normalized(); }

// Angles (z, x, y) in degrees with q = Rz(z) Rx(x) Ry(y): BVH multiplies rotation channels in
// file order, and the channels are written Z, X, Y.
vec3 zxy_degrees(const quat& q) {
  const Eigen::Matrix3d m = q.toRotationMatrix();
  // R = Rz(a) Rx(b) Ry(c): m(2,1) = sin b, m(0,1) = -sin a cos b, m(1,1) = cos a cos b,
  // m(2,0) = -cos b sin c, m(2,2) = cos b cos c.
  const double b = std::asin(std::clamp(m(2, 1), -1.0, 1.0));
  const double a = std::atan2(-m(0, 1), m(1, 1));
  const double c = std::atan2(-m(2, 0), m(2, 2));
  constexpr double deg = 180.0 / std::numbers::pi;
  return {a * deg, b * deg, c * deg};
}

// The pose at time t, slerp between the recorded frames around it (clamped to the recording).
recorded_frame sample_at(const pose_recording& rec, double t) {
  const auto& fs = rec.frames;
  const auto after =
      std::lower_bound(fs.begin(), fs.end(), t, [](const recorded_frame& f, double v) { return f.t < v; });
  if (after == fs.begin()) return fs.front();
  if (after == fs.end()) return fs.back();
  const recorded_frame& b = *after;
  const recorded_frame& a = *(after - 1);
  const double span = b.t - a.t;
  const double u = span > 0 ? (t - a.t) / span : 1.0;
  recorded_frame out;
  out.t = t;
  out.seq = a.seq;
  for (int k = 0; k < 3; ++k) out.root[k] = a.root[k] + u * (b.root[k] - a.root[k]);
  out.rotations.resize(a.rotations.size());
  for (size_t i = 0; i < a.rotations.size(); ++i) {
    const quat q = quat_of(a.rotations[i]).slerp(u, quat_of(b.rotations[i]));
    out.rotations[i] = {q.w(), q.x(), q.y(), q.z()};
  }
  return out;
}

}  // namespace

synthesizer::bvh_motion to_bvh_motion(const pose_recording& rec, const bvh_export_settings& settings) {
  using synthesizer::bvh_channel;
  if (rec.bones.empty()) throw std::invalid_argument("the recording has no skeleton");
  if (rec.frames.empty()) throw std::invalid_argument("the recording has no frames");
  synthesizer::bvh_motion m;
  std::vector<bool> has_child(rec.bones.size(), false);
  for (const auto& b : rec.bones)
    if (b.parent >= 0) has_child[b.parent] = true;
  for (size_t i = 0; i < rec.bones.size(); ++i) {
    const recorded_bone& b = rec.bones[i];
    synthesizer::bvh_joint j;
    const auto renamed = settings.bone_names.find(b.name);
    j.name = renamed != settings.bone_names.end() ? renamed->second : b.name;
    j.parent = b.parent;
    // The root's offset is zero: its position channels carry the recorded root (hips) position.
    j.offset = b.parent < 0 ? vec3::Zero() : vec3(b.rest[0], b.rest[1], b.rest[2]);
    if (b.parent < 0)
      j.channels = {bvh_channel::x_position, bvh_channel::y_position, bvh_channel::z_position};
    j.channels.insert(j.channels.end(),
                      {bvh_channel::z_rotation, bvh_channel::x_rotation, bvh_channel::y_rotation});
    j.first_channel = m.channel_count;
    m.channel_count += static_cast<int>(j.channels.size());
    if (!has_child[i]) {
      // A leaf ends a short way along its own direction, so importers draw it with a length.
      const vec3 dir(b.rest[0], b.rest[1], b.rest[2]);
      j.has_end_site = true;
      j.end_site = dir.norm() > 1e-9 ? vec3(0.25 * dir) : vec3(0, 0.05, 0);
    }
    m.joints.push_back(std::move(j));
  }

  std::vector<recorded_frame> frames;
  const double t0 = rec.frames.front().t, t1 = rec.frames.back().t;
  if (settings.fps > 0 && rec.frames.size() > 1 && t1 > t0) {
    m.frame_time = 1.0 / settings.fps;
    // The small epsilon keeps a frame that lands on the last recorded time despite rounding.
    const auto count = static_cast<size_t>(std::floor((t1 - t0) * settings.fps + 1e-6)) + 1;
    for (size_t k = 0; k < count; ++k)
      frames.push_back(sample_at(rec, t0 + static_cast<double>(k) / settings.fps));
  } else {
    frames = rec.frames;
    m.frame_time = rec.frames.size() > 1 && t1 > t0 ? (t1 - t0) / double(rec.frames.size() - 1) : 1.0 / 60.0;
  }

  m.frame_count = static_cast<int>(frames.size());
  m.values.reserve(frames.size() * size_t(m.channel_count));
  for (const auto& f : frames) {
    for (size_t i = 0; i < rec.bones.size(); ++i) {
      if (rec.bones[i].parent < 0)
        for (double v : f.root) m.values.push_back(v);
      const vec3 a = zxy_degrees(quat_of(f.rotations[i]));
      m.values.insert(m.values.end(), {a.x(), a.y(), a.z()});
    }
  }
  return m;
}

std::string to_bvh_text(const pose_recording& rec, const bvh_export_settings& settings) {
  return synthesizer::write_bvh(to_bvh_motion(rec, settings));
}

}  // namespace marionette::sinks
