#include "variation.hpp"

#include <cmath>

namespace marionette::recognizer {

namespace {

double ratio(double a, double b) {
  return (std::isfinite(a) && std::isfinite(b) && b > 0.0) ? a / b : not_a_number;
}

vec3 offset(const vec3& a, const vec3& b) {
  if (!known(a) || !known(b)) return nan3;
  return {wrap_angle(a[0] - b[0]), wrap_angle(a[1] - b[1]), wrap_angle(a[2] - b[2])};
}

}  // namespace

variation compare_to_template(const gesture_sample& gesture, const gesture_sample& templ) {
  variation v;
  v.duration = gesture.duration;
  v.speed = ratio(templ.duration, gesture.duration);
  v.amplitude = ratio(gesture.amplitude, templ.amplitude);
  v.orientation = offset(gesture.orientation, templ.orientation);
  return v;
}

variation compare_prefix(double elapsed, double amplitude, const vec3& orientation,
                         const gesture_sample& templ, std::size_t matched) {
  variation v;
  v.duration = elapsed;
  const auto& t = templ.features.t;
  // The template's time into its stroke: its rows begin `lead` seconds before the stroke.
  if (matched >= 1 && matched <= t.size()) {
    const double into = t[matched - 1] - t.front() - templ.lead;
    if (into > 0.0) v.speed = ratio(into, elapsed);
  }
  v.amplitude = ratio(amplitude, templ.amplitude);
  v.orientation = offset(orientation, templ.orientation);
  return v;
}

}  // namespace marionette::recognizer
