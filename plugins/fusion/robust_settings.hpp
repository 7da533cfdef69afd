// Settings of the robust filter, grouped by step. Defaults are physical time constants and
// thresholds, independent of the sample rate. Plain values: thread-safe.
#pragma once

#include "quaternion.hpp"

namespace marionette::fusion {

struct robust_settings {
  // Inclination: time constant (s) of the low-pass filter applied to the acceleration in the
  // almost-inertial frame. Hand translations average out over it; larger trusts the gyro longer.
  double tau_accel = 3.0;
  // Heading: time constant (s) of the first-order correction of the heading from the magnetometer.
  double tau_mag = 9.0;

  // Gyro bias estimation.
  bool bias_in_motion = true;                   // from the inclination correction while moving
  bool bias_at_rest = true;                     // from the low-passed gyro while at rest
  double bias_sigma_init = 0.5 * deg_to_rad;    // rad/s, prior uncertainty of the bias
  double bias_forgetting_time = 100.0;          // s, the uncertainty regrows by 0.1 deg/s over this
  double bias_clip = 2.0 * deg_to_rad;          // rad/s, the largest bias (and error) considered
  double bias_sigma_motion = 0.1 * deg_to_rad;  // rad/s, noise of the bias measurement in motion
  double bias_vertical_forgetting = 1e-4;       // weight of the (unobservable) vertical axis in motion
  double bias_sigma_rest = 0.03 * deg_to_rad;   // rad/s, noise of the bias measurement at rest

  // Rest detection: both the gyro and the accelerometer stay close to their low-passed values.
  double rest_min_time = 1.5;                     // s, stillness needed before rest is declared
  double rest_filter_tau = 0.5;                   // s, low-pass used as the reference
  double rest_gyro_threshold = 2.0 * deg_to_rad;  // rad/s
  double rest_accel_threshold = 0.5;              // m/s^2

  // Magnetic disturbance detection and rejection.
  bool mag_rejection = true;
  double mag_current_tau = 0.05;                 // s, low-pass of the measured norm and dip
  double mag_ref_tau = 20.0;                     // s, adaptation of the learned reference norm and dip
  double mag_norm_threshold = 0.1;               // relative deviation of the norm from the reference
  double mag_dip_threshold = 10.0 * deg_to_rad;  // rad, deviation of the dip angle
  double mag_new_time = 20.0;                    // s of consistent field in motion to accept a new reference
  double mag_new_first_time = 5.0;               // s, the same for the very first reference
  double mag_new_min_gyro = 20.0 * deg_to_rad;   // rad/s, motion needed for that time to count
  double mag_min_undisturbed_time = 0.5;         // s of agreement before a disturbance ends
  double mag_max_rejection_time = 60.0;          // s, longest full rejection; then the gain is reduced
  double mag_rejection_factor = 2.0;             // gain divisor after that, and rejection time recovery
};

}  // namespace marionette::fusion
