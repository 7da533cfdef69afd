#include "pose_player.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::synthesizer {

avatar_frame relaxed_pose() {
  avatar_frame f;
  f.root = avatar_bones()[hips].rest;
  for (quat& q : f.rotation) q = quat::Identity();
  f.rotation[left_upper_arm] = axis_rotation(2, -70.0 * rad_per_deg);  // +X arm down
  f.rotation[right_upper_arm] = axis_rotation(2, 70.0 * rad_per_deg);  // -X arm down
  f.rotation[left_lower_arm] = axis_rotation(1, -10.0 * rad_per_deg);
  f.rotation[right_lower_arm] = axis_rotation(1, 10.0 * rad_per_deg);
  return f;
}

namespace {
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}
avatar_frame mix(const avatar_frame& a, const avatar_frame& b, double w) {
  avatar_frame out;
  out.root = (1.0 - w) * a.root + w * b.root;
  for (int k = 0; k < bone_count; ++k) out.rotation[k] = a.rotation[k].slerp(w, b.rotation[k]);
  return out;
}
// A played clip's pose with its horizontal start moved under the avatar.
avatar_frame anchored(const avatar_clip& clip, double time) {
  avatar_frame f = sample_clip(clip, time);
  f.root.x() -= clip.frames.front().root.x();
  f.root.z() -= clip.frames.front().root.z();
  return f;
}
}  // namespace

pose_player::pose_player(pose_player_settings s) : settings_(s) { from_ = last_ = relaxed_pose(); }

void pose_player::set_idle(std::shared_ptr<const avatar_clip> loop) { idle_ = std::move(loop); }

avatar_frame pose_player::idle_at(double t) const {
  if (!idle_ || idle_->frames.size() < 2) return relaxed_pose();
  const double d = idle_->duration();
  return anchored(*idle_, std::fmod(std::max(t, 0.0), d));
}

void pose_player::play(std::shared_ptr<const avatar_clip> motion, std::string tag, double t, double rate,
                       bool keep_phase) {
  if (!motion || motion->frames.empty()) return;
  if (!(keep_phase && motion_)) {
    phase_ = 0.0;
    transition_start_ = t;
    from_ = last_;
  }
  motion_ = std::move(motion);
  tag_ = std::move(tag);
  rate_ = rate;
}

void pose_player::stop(double t) {
  if (!motion_) return;
  motion_.reset();
  tag_.clear();
  offset_bone_ = -1;  // the orientation offset belongs to the motion; from_ keeps it and eases out
  transition_start_ = t;
  from_ = last_;
}

avatar_frame pose_player::advance(double t) {
  const double dt = started_ ? std::clamp(t - last_t_, 0.0, 0.5) : 0.0;
  started_ = true;
  last_t_ = std::max(last_t_, t);
  avatar_frame f;
  bool ended = false;
  if (motion_) {
    phase_ += dt * rate_;
    ended = phase_ >= motion_->duration();
    f = anchored(*motion_, std::min(phase_, motion_->duration()));
    if (settings_.blend_in_time > 0.0)
      f = mix(from_, f, smoothstep((t - transition_start_) / settings_.blend_in_time));
  } else
    f = mix(from_, idle_at(t), smoothstep((t - transition_start_) / settings_.return_time));
  if (offset_bone_ >= 0 && offset_bone_ < bone_count)
    f.rotation[offset_bone_] = offset_ * f.rotation[offset_bone_];
  for (const auto& [bone, q] : puppet_)
    if (bone >= 0 && bone < bone_count) f.rotation[bone] = q * f.rotation[bone];
  // sign continuity frame to frame
  for (int k = 0; k < bone_count; ++k)
    f.rotation[k] = same_hemisphere(f.rotation[k].normalized(), last_.rotation[k]);
  last_ = f;
  if (ended) stop(t);  // from here back to idle
  return f;
}

}  // namespace marionette::synthesizer
