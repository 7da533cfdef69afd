#include "live_recognizer.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::recognizer {

namespace {

// The magnitude the amplitude feature is the RMS of (see motion_amplitude()).
double motion_magnitude(const motion_frame& f) {
  if (known(f.linear_accel)) return norm(f.linear_accel);
  if (known(f.accel)) return norm(f.accel) - standard_gravity;
  if (known(f.gyro)) return norm(f.gyro);
  return 0.0;
}

std::vector<report_candidate> named(const std::vector<gesture_class>& classes,
                                    const std::vector<candidate>& c) {
  std::vector<report_candidate> out;
  for (const auto& x : c) out.push_back({classes[x.class_index].name, x.distance, x.threshold});
  return out;
}

}  // namespace

live_recognizer::live_recognizer(const recognizer_settings& settings,
                                 const std::vector<gesture_class>* classes)
    : settings_(settings), classes_(classes), segmenter_(settings.segmentation) {
  settings_.classifier.dtw = settings_.dtw;
}

double live_recognizer::cut_start(const segment_event& e) const {
  // The stroke's length is not known yet: the partial matches start with the longest lead-in.
  return e.by_button ? e.start_t : e.start_t - settings_.segmentation.padding;
}

void live_recognizer::classes_changed() {
  // Matchers point into the classes: drop them; the gesture in progress gets no more partials.
  matches_.clear();
  stream_.reset();
}

void live_recognizer::begin_partials() {
  matches_.clear();
  stream_.reset();
  energy_ = 0.0;
  frames_in_gesture_ = 0;
  last_partial_t_ = -1e300;
  if (!settings_.early.enabled || buffer_.empty() || classes_->empty()) return;
  const auto channels = available_channels(settings_.features, buffer_.front());
  stream_ = std::make_unique<feature_stream>(channels, buffer_.front());
  raw_row_.assign(stream_->dims(), 0.0);
  row_.assign(stream_->dims(), 0.0);
  for (std::size_t c = 0; c < classes_->size(); ++c)
    for (std::size_t e : (*classes_)[c].templates) {
      const auto& s = (*classes_)[c].examples[e].sample;
      if (s.features.dims == stream_->dims() && s.offset.size() == s.features.dims && !s.features.empty())
        matches_.push_back({c, e, open_end_matcher(&s.features, settings_.dtw), s.lead});
    }
}

void live_recognizer::feed_partials(const motion_frame& f, std::vector<gesture_report>& out) {
  if (!stream_) return;
  stream_->push(f, raw_row_.data());
  if (f.t >= start_t_) {  // the amplitude is the stroke's, without the lead-in
    const double m = motion_magnitude(f);
    energy_ += m * m;
    ++frames_in_gesture_;
  }
  const std::size_t keep = std::max<std::size_t>(1, settings_.classifier.candidates);
  std::vector<candidate> best(classes_->size());
  std::vector<std::size_t> matched(classes_->size(), 0);
  for (std::size_t c = 0; c < best.size(); ++c) {
    best[c].class_index = c;
    best[c].threshold = (*classes_)[c].threshold;
  }
  for (auto& pm : matches_) {
    // Each template is matched from as far before the stroke as its own rows begin.
    if (f.t < start_t_ - pm.lead - 1e-9) continue;
    const auto& s = (*classes_)[pm.class_index].examples[pm.example_index].sample;
    for (std::size_t d = 0; d < row_.size(); ++d) row_[d] = (raw_row_[d] - s.offset[d]) * s.scale[d];
    const open_end_result r = pm.matcher.push(row_.data());
    if (r.distance < best[pm.class_index].distance) {
      best[pm.class_index].distance = r.distance;
      best[pm.class_index].example_index = pm.example_index;
      matched[pm.class_index] = r.matched;
    }
  }
  if (f.t - last_partial_t_ < settings_.early.interval) return;
  std::vector<candidate> sorted = best;
  std::sort(sorted.begin(), sorted.end(),
            [](const candidate& a, const candidate& b) { return a.distance < b.distance; });
  if (sorted.empty() || !std::isfinite(sorted.front().distance)) return;
  const candidate& lead = sorted.front();
  const auto& templ = (*classes_)[lead.class_index].examples[lead.example_index].sample;
  const double progress =
      static_cast<double>(matched[lead.class_index]) / static_cast<double>(templ.features.length());
  if (progress < settings_.early.min_progress) return;
  last_partial_t_ = f.t;
  gesture_report r;
  r.kind = MAR_GESTURE_PARTIAL;
  r.t = f.t;
  r.name = (*classes_)[lead.class_index].name;
  r.distance = lead.distance;
  r.threshold = lead.threshold;
  r.start_t = start_t_;
  r.end_t = f.t;
  r.progress = std::min(1.0, progress);
  const auto first = std::lower_bound(buffer_.begin(), buffer_.end(), start_t_,
                                      [](const motion_frame& x, double t) { return x.t < t; });
  const vec3 orientation = mean_orientation(std::span<const motion_frame>(&*first, buffer_.end() - first));
  r.var = compare_prefix(
      f.t - start_t_, std::sqrt(energy_ / static_cast<double>(std::max<std::size_t>(1, frames_in_gesture_))),
      orientation, templ, matched[lead.class_index]);
  r.sub_segments = std::max(1u, segmenter_.sub_segments());
  sorted.resize(std::min(keep, sorted.size()));
  while (!sorted.empty() && !std::isfinite(sorted.back().distance)) sorted.pop_back();
  r.candidates = named(*classes_, sorted);
  out.push_back(std::move(r));
}

void live_recognizer::on_segment(const segment_event& e, double t, std::vector<gesture_report>& out) {
  if (e.kind == segment_event::started) {
    start_t_ = e.start_t;
    gesture_report r;
    r.kind = MAR_GESTURE_START;
    r.t = t;
    r.start_t = r.end_t = e.start_t;
    out.push_back(r);
    begin_partials();
    // Catch up on the frames buffered since the segment began (no partial for those).
    const double interval = settings_.early.interval;
    settings_.early.interval = 1e300;
    std::vector<gesture_report> ignored;
    for (const auto& f : buffer_)
      if (f.t >= cut_start(e)) feed_partials(f, ignored);
    settings_.early.interval = interval;
    return;
  }
  if (e.kind != segment_event::ended) return;
  // The same cut as a recorded example's (gesture_frames): padded unless the button delimited it.
  const double stroke = e.end_t - e.start_t;
  const double start_t = e.by_button ? e.start_t : e.start_t - stroke_padding(settings_.segmentation, stroke);
  const double end_t =
      e.by_button ? e.end_t : e.end_t + stroke_trailing_padding(settings_.segmentation, stroke);
  std::vector<motion_frame> frames;
  for (const auto& f : buffer_)
    if (f.t >= start_t && f.t <= end_t) frames.push_back(f);
  auto sample = std::make_shared<gesture_sample>(
      frames.empty() ? gesture_sample{}
                     : extract_gesture(frames, settings_.features, e.start_t - frames.front().t,
                                       frames.back().t - e.end_t));
  sample->sub_segments = e.sub_segments;
  gesture_report end;
  end.kind = MAR_GESTURE_END;
  end.t = t;
  end.start_t = e.start_t;
  end.end_t = e.end_t;
  end.sub_segments = e.sub_segments;
  end.var.duration = sample->duration;
  end.sample = sample;
  out.push_back(end);

  gesture_report r = end;
  const classification c = classify(*classes_, sample->features, settings_.classifier);
  r.kind = c.accepted ? MAR_GESTURE_RECOGNIZED : MAR_GESTURE_REJECTED;
  if (!c.accepted) r.sample.reset();
  if (!c.candidates.empty()) {
    const candidate& best = c.candidates.front();
    r.name = (*classes_)[best.class_index].name;
    r.distance = best.distance;
    r.threshold = best.threshold;
    r.var = compare_to_template(*sample, (*classes_)[best.class_index].examples[best.example_index].sample);
    r.candidates = named(*classes_, c.candidates);
  }
  out.push_back(std::move(r));
  matches_.clear();
  stream_.reset();
}

std::vector<gesture_report> live_recognizer::push(const motion_frame& f) {
  std::vector<gesture_report> out;
  const bool was = segmenter_.candidate() || segmenter_.in_gesture();
  const segment_event e = segmenter_.push(f);
  if (!was) {
    // Between gestures only the last `padding` seconds are kept: the lead-in of the next one.
    const double keep_from = f.t - settings_.segmentation.padding;
    const auto first =
        std::find_if(buffer_.begin(), buffer_.end(), [&](const motion_frame& x) { return x.t >= keep_from; });
    buffer_.erase(buffer_.begin(), first);
  }
  if (segmenter_.candidate() || segmenter_.in_gesture() || e.kind == segment_event::ended ||
      settings_.segmentation.padding > 0.0)
    buffer_.push_back(f);
  if (e.kind == segment_event::started) {
    on_segment(e, f.t, out);
  } else if (segmenter_.in_gesture() && e.kind == segment_event::none) {
    feed_partials(f, out);
  }
  if (e.kind == segment_event::ended) {
    on_segment(e, f.t, out);
    if (segmenter_.in_gesture()) {  // a button press ended an automatic segment and began its own
      buffer_.assign(1, f);
      segment_event s;
      s.kind = segment_event::started;
      s.start_t = f.t;
      on_segment(s, f.t, out);
    } else {
      buffer_.clear();
    }
  }
  return out;
}

std::vector<gesture_report> live_recognizer::flush() {
  std::vector<gesture_report> out;
  const double t = buffer_.empty() ? 0.0 : buffer_.back().t;
  const segment_event e = segmenter_.flush();
  if (e.kind == segment_event::ended) on_segment(e, t, out);
  buffer_.clear();
  return out;
}

}  // namespace marionette::recognizer
