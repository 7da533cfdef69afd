// Synthetic hand gestures for the recognizer tests: rest, then a motion whose envelope rises and
// falls over `duration`, then rest; 100 Hz. `shape` picks the class: 0 a circle-like sweep, 1 a
// shake, 2 a twist.
#pragma once

#include <cmath>
#include <vector>

#include "motion_frame.hpp"

namespace recognizer_test {

using marionette::recognizer::motion_frame;
using marionette::recognizer::standard_gravity;

inline std::vector<motion_frame> synthetic_gesture(int shape, double duration, double gain = 1.0,
                                                   double t0 = 0.0, double rest = 0.6) {
  constexpr double pi = 3.14159265358979323846;
  std::vector<motion_frame> out;
  const double total = rest + duration + rest;
  for (int i = 0; i * 0.01 <= total + 1e-9; ++i) {
    motion_frame f;
    const double t = i * 0.01;
    f.t = t0 + t;
    f.accel = {0.0, 0.0, standard_gravity};
    f.mag = {20.0, 0.0, -40.0};
    f.linear_accel = {0.0, 0.0, 0.0};
    f.gyro = {0.0, 0.0, 0.0};
    f.euler = {0.0, 0.0, 0.3};
    const double u = (t - rest) / duration;
    if (u > 0.0 && u < 1.0) {
      const double env = std::sin(pi * u) * gain;
      const double p = 2.0 * pi * u;
      if (shape == 0) {
        f.linear_accel = {6.0 * env * std::cos(p), 6.0 * env * std::sin(p), 0.0};
        f.gyro = {0.0, 0.0, 3.0 * env};
        f.euler = {0.0, 0.0, 0.3 + 1.2 * (1.0 - std::cos(pi * u))};
      } else if (shape == 1) {
        f.linear_accel = {8.0 * env * std::sin(3.0 * p), 0.0, 0.0};
        f.gyro = {2.0 * env * std::cos(3.0 * p), 0.0, 0.0};
        f.euler = {0.4 * env * std::sin(3.0 * p), 0.0, 0.3};
      } else {
        f.linear_accel = {0.0, 0.0, 4.0 * env};
        f.gyro = {0.0, 4.0 * env * std::sin(p), 0.0};
        f.euler = {0.0, 0.8 * env, 0.3};
      }
      f.accel = {f.linear_accel[0], f.linear_accel[1], f.linear_accel[2] + standard_gravity};
    }
    out.push_back(f);
  }
  return out;
}

}  // namespace recognizer_test
