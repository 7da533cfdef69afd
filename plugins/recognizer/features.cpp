#include "features.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "relative_rotation.hpp"

namespace marionette::recognizer {

namespace {

const vec3& group_of(const motion_frame& f, const std::string& name) {
  if (name == "linear_accel") return f.linear_accel;
  if (name == "linear_accel_local") return f.linear_accel;
  if (name == "linear_accel_body") return f.linear_accel_body;
  if (name == "gyro") return f.gyro;
  if (name == "euler" || name == "rotation" || name == "tilt") return f.euler;
  if (name == "accel") return f.accel;
  return f.mag;
}

// Unit scale of a channel group, for the z-score floor.
double unit_scale(const std::string&) { return 1.0; }

}  // namespace

double wrap_angle(double a) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  a = std::fmod(a + std::numbers::pi, two_pi);
  if (a <= 0.0) a += two_pi;
  return a - std::numbers::pi;
}

bool is_feature_channel(const std::string& name) {
  return name == "linear_accel" || name == "linear_accel_local" || name == "linear_accel_body" ||
         name == "gyro" || name == "euler" || name == "rotation" || name == "tilt" || name == "accel" ||
         name == "mag" || name == "extra";
}

std::size_t channel_width(const std::string& name, const motion_frame& sample) {
  if (name == "extra") return sample.extra.size();
  if (!is_feature_channel(name)) return 0;
  return known(group_of(sample, name)) ? 3 : 0;
}

std::vector<feature_channel> available_channels(const feature_settings& settings,
                                                const motion_frame& sample) {
  std::vector<feature_channel> out;
  for (const auto& c : settings.channels)
    if (channel_width(c.name, sample) > 0) out.push_back(c);
  return out;
}

feature_stream::feature_stream(std::vector<feature_channel> channels, const motion_frame& first)
    : channels_(std::move(channels)), extra_(first.extra.size()), euler_prev_(first.euler) {
  for (const auto& c : channels_) dims_ += channel_width(c.name, first);
  const double yaw = std::isnan(first.euler[2]) ? 0.0 : first.euler[2];
  heading_cos_ = std::cos(yaw);
  heading_sin_ = std::sin(yaw);
  if (known(first.euler)) start_q_ = quat_from_euler(first.euler);
}

void feature_stream::push(const motion_frame& f, double* row) {
  std::size_t k = 0;
  for (const auto& c : channels_) {
    if (c.name == "extra") {
      for (std::size_t e = 0; e < extra_; ++e) row[k++] = e < f.extra.size() ? f.extra[e] : not_a_number;
    } else if (c.name == "euler") {
      // Unwrapped, relative to the gesture's first sample, so a yaw near +-pi stays continuous.
      for (int a = 0; a < 3; ++a) {
        euler_unwrapped_[a] += wrap_angle(f.euler[a] - euler_prev_[a]);
        row[k++] = euler_unwrapped_[a];
      }
      euler_prev_ = f.euler;
    } else if (c.name == "rotation") {
      const vec3 r =
          known(f.euler) ? rotation_since(start_q_, quat_from_euler(f.euler)) : vec3{0.0, 0.0, 0.0};
      for (int a = 0; a < 3; ++a) row[k++] = r[a];
    } else if (c.name == "tilt") {
      const vec3 u = known(f.euler) ? up_in_sensor(quat_from_euler(f.euler)) : vec3{0.0, 0.0, 0.0};
      for (int a = 0; a < 3; ++a) row[k++] = u[a];
    } else if (c.name == "linear_accel_local") {
      // The earth-frame vector turned about the vertical by minus the starting heading: the same
      // stroke gives the same rows whichever way the user faces.
      const vec3& v = f.linear_accel;
      row[k++] = heading_cos_ * v[0] + heading_sin_ * v[1];
      row[k++] = -heading_sin_ * v[0] + heading_cos_ * v[1];
      row[k++] = v[2];
    } else {
      const vec3& v = group_of(f, c.name);
      for (int a = 0; a < 3; ++a) row[k++] = v[a];
    }
  }
  for (std::size_t d = 0; d < dims_; ++d)
    if (std::isnan(row[d])) row[d] = 0.0;
}

series raw_features(std::span<const motion_frame> frames, const std::vector<feature_channel>& channels) {
  if (frames.empty()) return series(0);
  feature_stream stream(channels, frames.front());
  series s(stream.dims());
  if (stream.dims() == 0) return s;
  s.values.reserve(frames.size() * stream.dims());
  s.t.reserve(frames.size());
  std::vector<double> row(stream.dims());
  for (const auto& f : frames) {
    stream.push(f, row.data());
    s.push_back(row, f.t);
  }
  return s;
}

void normalise_features(series& features, std::span<const motion_frame> frames,
                        const std::vector<feature_channel>& channels, const feature_settings& settings,
                        std::vector<double>* offsets, std::vector<double>* scales) {
  const std::size_t n = features.length(), dims = features.dims;
  if (offsets) offsets->assign(dims, 0.0);
  if (scales) scales->assign(dims, 1.0);
  if (n == 0) return;
  const bool zscore = settings.normalise == "zscore", group = settings.normalise == "group";
  std::size_t k = 0;
  for (const auto& c : channels) {
    const std::size_t width = frames.empty() ? 0 : channel_width(c.name, frames.front());
    // Mean and variance of each dimension of the group.
    std::vector<double> mean(width, 0.0), var(width, 0.0);
    for (std::size_t d = 0; d < width; ++d) {
      for (std::size_t i = 0; i < n; ++i) mean[d] += features.values[i * dims + k + d];
      mean[d] /= static_cast<double>(n);
      for (std::size_t i = 0; i < n; ++i) {
        const double e = features.values[i * dims + k + d] - mean[d];
        var[d] += e * e;
      }
      var[d] /= static_cast<double>(n);
    }
    // "group": one spread for the three axes of a vector, so its direction is kept.
    double pooled = 0.0;
    for (double v : var) pooled += v;
    pooled = width ? pooled / static_cast<double>(width) : 0.0;
    const bool pool = group && c.name != "extra";
    for (std::size_t d = 0; d < width; ++d) {
      double scale = 1.0, offset = 0.0;
      if (zscore || group) {
        offset = mean[d];
        const double sd = std::sqrt(pool ? pooled : var[d]);
        scale = 1.0 / std::max(sd, settings.zscore_floor * unit_scale(c.name));
      }
      const std::size_t col = k + d;
      for (std::size_t i = 0; i < n; ++i)
        features.values[i * dims + col] = (features.values[i * dims + col] - offset) * scale * c.weight;
      if (offsets) (*offsets)[col] = offset;
      if (scales) (*scales)[col] = scale * c.weight;
    }
    k += width;
  }
}

double motion_amplitude(std::span<const motion_frame> frames) {
  if (frames.empty()) return not_a_number;
  const bool linear = known(frames.front().linear_accel);
  const bool gyro = known(frames.front().gyro);
  const bool accel = known(frames.front().accel);
  if (!linear && !gyro && !accel) return not_a_number;
  double sum = 0.0;
  for (const auto& f : frames) {
    double m;
    if (linear)
      m = norm(f.linear_accel);
    else if (accel)
      m = norm(f.accel) - standard_gravity;  // gravity-free magnitude, approximately
    else
      m = norm(f.gyro);
    sum += m * m;
  }
  return std::sqrt(sum / static_cast<double>(frames.size()));
}

vec3 mean_orientation(std::span<const motion_frame> frames) {
  if (frames.empty() || !known(frames.front().euler)) return nan3;
  vec3 out{};
  for (int a = 0; a < 3; ++a) {
    double s = 0.0, c = 0.0;
    for (const auto& f : frames) {
      s += std::sin(f.euler[a]);
      c += std::cos(f.euler[a]);
    }
    out[a] = std::atan2(s, c);
  }
  return out;
}

void smooth_features(series& features, double window) {
  const std::size_t n = features.length(), dims = features.dims;
  if (window <= 0.0 || n < 3 || features.t.size() != n) return;
  // A centred moving average over `window` seconds of sensor time (sample-rate independent).
  const double half = 0.5 * window;
  std::vector<double> out(features.values.size(), 0.0), sum(dims, 0.0);
  std::size_t lo = 0, hi = 0;  // rows [lo, hi) are in the window of row i
  for (std::size_t i = 0; i < n; ++i) {
    while (hi < n && features.t[hi] <= features.t[i] + half) {
      for (std::size_t d = 0; d < dims; ++d) sum[d] += features.values[hi * dims + d];
      ++hi;
    }
    while (features.t[lo] < features.t[i] - half) {
      for (std::size_t d = 0; d < dims; ++d) sum[d] -= features.values[lo * dims + d];
      ++lo;
    }
    const double count = static_cast<double>(hi - lo);
    for (std::size_t d = 0; d < dims; ++d) out[i * dims + d] = sum[d] / count;
  }
  features.values = std::move(out);
}

void set_padding(gesture_sample& g, double lead, double trail) {
  g.lead = std::max(0.0, lead);
  g.trail = std::max(0.0, trail);
  g.duration = std::max(0.0, g.features.duration() - g.lead - g.trail);
}

gesture_sample extract_gesture(std::span<const motion_frame> frames, const feature_settings& settings,
                               double lead, double trail) {
  gesture_sample g;
  if (frames.empty()) return g;
  const auto channels = available_channels(settings, frames.front());
  g.features = raw_features(frames, channels);
  smooth_features(g.features, settings.smoothing);
  normalise_features(g.features, frames, channels, settings, &g.offset, &g.scale);
  set_padding(g, lead, trail);
  // The variation statistics describe the stroke itself, not the padding around it.
  const double from = frames.front().t + g.lead, to = frames.back().t - g.trail;
  auto first = frames.begin();
  while (first != frames.end() && first->t < from - 1e-9) ++first;
  auto last = first;
  while (last != frames.end() && last->t <= to + 1e-9) ++last;
  const std::span<const motion_frame> stroke =
      last - first >= 1 ? std::span<const motion_frame>(&*first, static_cast<std::size_t>(last - first))
                        : frames;
  g.amplitude = motion_amplitude(stroke);
  g.orientation = mean_orientation(stroke);
  return g;
}

}  // namespace marionette::recognizer
