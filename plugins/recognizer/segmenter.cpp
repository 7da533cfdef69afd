#include "segmenter.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::recognizer {

double accel_magnitude(const motion_frame& f) {
  return known(f.linear_accel) ? norm(f.linear_accel) : not_a_number;  // eq (13)
}

raw_accel_magnitude::raw_accel_magnitude(const segmentation_settings& s)
    : time_constant_(s.gyro_threshold > 0 ? s.accel_threshold / (standard_gravity * s.gyro_threshold) : 0.5) {
}

double raw_accel_magnitude::push(double t, const vec3& accel) {
  if (!seen_) {
    seen_ = true;
    mean_ = accel;
  } else {
    const double k = 1.0 - std::exp(-std::max(0.0, t - last_t_) / time_constant_);
    for (int i = 0; i < 3; ++i) mean_[i] += k * (accel[i] - mean_[i]);
  }
  last_t_ = t;
  return norm({accel[0] - mean_[0], accel[1] - mean_[1], accel[2] - mean_[2]});
}

double gyro_magnitude(const motion_frame& f) {
  return known(f.gyro) ? norm(f.gyro) : not_a_number;
}  // eq (14)

double stroke_padding(const segmentation_settings& s, double stroke_duration) {
  return std::max(0.0, std::min(s.padding, s.padding_fraction * stroke_duration));
}

double stroke_trailing_padding(const segmentation_settings& s, double stroke_duration) {
  // The segmenter reports an end merge_gap after the last moving sample: no more is buffered.
  return std::min(stroke_padding(s, stroke_duration), s.merge_gap);
}

segmenter::segmenter(segmentation_settings settings)
    : settings_(std::move(settings)), raw_accel_(settings_) {}

void segmenter::reset() {
  active_ = started_ = button_ = moving_ = false;
  gyro_time_ = 0.0;
  sub_segments_ = 0;
}

segment_event segmenter::finish(double end_t) {
  segment_event e;
  if (started_) {
    e.kind = segment_event::ended;
    e.start_t = start_t_;
    e.end_t = end_t;
    e.sub_segments = sub_segments_ == 0 ? 1 : sub_segments_;
    e.by_button = button_;
  }
  reset();
  return e;
}

segment_event segmenter::flush() { return finish(button_ ? last_t_ : last_active_t_); }

segment_event segmenter::push(const motion_frame& f) {
  const double dt = seen_ ? std::max(0.0, f.t - last_t_) : 0.0;
  seen_ = true;
  last_t_ = f.t;
  // Without fusion: with a gyroscope, which sees the turns, the accelerometer's part is the
  // pushes, ||accel| - g|; without one it must see the turns as well.
  const double g = gyro_magnitude(f);
  double a = accel_magnitude(f);
  if (std::isnan(a) && known(f.accel))
    a = std::isnan(g) ? raw_accel_.push(f.t, f.accel) : std::fabs(norm(f.accel) - standard_gravity);
  has_gyro_ = !std::isnan(g);
  const bool accel_moving = !std::isnan(a) && a > settings_.accel_threshold;
  const bool gyro_moving = !std::isnan(g) && g > settings_.gyro_threshold;
  const bool moving = accel_moving || gyro_moving;
  const bool use_button = settings_.mode != "auto";
  const bool use_thresholds = settings_.mode != "button";
  segment_event out;

  // Button mode (4.2): press starts, release ends; motion inside still counts sub-segments.
  if (use_button && (f.pressed & MAR_BUTTON_GESTURE)) {
    if (started_ && !button_) out = finish(last_active_t_);
    reset();
    active_ = started_ = button_ = true;
    start_t_ = last_active_t_ = f.t;
    sub_segments_ = 0;
    if (out.kind == segment_event::none) {
      out.kind = segment_event::started;
      out.start_t = f.t;
      out.by_button = true;
    }
    // (an ended auto segment is reported now; the button segment's start is implied by in_gesture())
  }
  if (button_) {
    if (moving) {
      if (!moving_ && (sub_segments_ == 0 || f.t - last_active_t_ >= settings_.min_pause)) ++sub_segments_;
      last_active_t_ = f.t;
    }
    moving_ = moving;
    if (f.released & MAR_BUTTON_GESTURE) return finish(f.t);
    if (f.t - start_t_ > settings_.max_duration) return finish(f.t);
    return out;
  }
  if (!use_thresholds) return out;

  // Threshold mode (4.1): moving samples, merged across pauses shorter than the temporal threshold.
  if (active_ && !moving && f.t - last_active_t_ > settings_.merge_gap) {
    const segment_event e = finish(last_active_t_);
    if (e.kind != segment_event::none) return e;
  }
  if (moving) {
    if (!active_) {
      active_ = true;
      start_t_ = f.t;
      sub_segments_ = 1;
    } else if (!moving_ && f.t - last_active_t_ >= settings_.min_pause) {
      ++sub_segments_;
    }
    last_active_t_ = f.t;
    if (gyro_moving) gyro_time_ += dt;
  }
  moving_ = moving;
  if (active_ && !started_) {
    const bool validated =
        !settings_.validate_with_gyro || !has_gyro_ || gyro_time_ >= settings_.min_gyro_time;
    if (validated && last_active_t_ - start_t_ >= settings_.min_duration) {
      started_ = true;
      out.kind = segment_event::started;
      out.start_t = start_t_;
    }
  }
  if (started_ && f.t - start_t_ > settings_.max_duration) return finish(f.t);
  return out;
}

std::vector<segment_event> find_segments(std::span<const motion_frame> frames,
                                         const segmentation_settings& s) {
  segmenter seg(s);
  std::vector<segment_event> out;
  for (const auto& f : frames) {
    const segment_event e = seg.push(f);
    if (e.kind == segment_event::ended) out.push_back(e);
  }
  const segment_event e = seg.flush();
  if (e.kind == segment_event::ended) out.push_back(e);
  return out;
}

}  // namespace marionette::recognizer
