// Turns a true motion state into what a MARG sensor would read: gyro with bias and noise,
// accelerometer (specific force, gravity included, sensor frame) and magnetometer.
#pragma once

#include "sensor/gesture_trajectory.hpp"

#include <marionette/plugin.h>

#include <Eigen/Core>

#include <cstdint>
#include <random>

namespace marionette::sensor {

// Sensor model. Defaults resemble a consumer MEMS part at 100 Hz; set the noise and bias to zero
// for exact readings. The distortions are what the calibration procedures estimate:
//   gyro  = omega + gyro_bias + noise
//   accel = diag(accel_scale) f + accel_bias + noise      (f: specific force, sensor frame)
//   mag   = mag_matrix B + mag_offset + noise             (B: the earth's field, sensor frame)
// so the fusion's calibration v = M (raw - offset) undoes them with M = diag(accel_scale)^-1 and
// M = mag_matrix^-1 (up to the scale and, for a matrix that is not symmetric, a rotation that the
// magnetometer alone cannot tell apart).
struct synthetic_imu_settings {
  double gyro_noise = 0.003;                       // rad/s, standard deviation per sample
  double accel_noise = 0.02;                       // m/s^2
  double mag_noise = 0.3;                          // uT
  Eigen::Vector3d gyro_bias{0.01, -0.006, 0.004};  // rad/s, constant
  Eigen::Vector3d accel_bias{0.05, -0.03, 0.02};   // m/s^2, constant: the accelerometer's offset
  Eigen::Vector3d accel_scale{1.0, 1.0, 1.0};      // per-axis gain
  Eigen::Vector3d mag_offset{0.0, 0.0, 0.0};       // uT, hard iron
  Eigen::Vector3d earth_field{0.0, 20.0, -42.0};   // uT in ENU: north and down, mid latitudes
  double gravity = 9.80665;                        // m/s^2
  double temperature = 27.5;                       // degC, reported with every sample
  uint32_t seed = 1;                               // noise generator seed
  // Soft iron D, applied before the hard iron: mag = D B + mag_offset.
  Eigen::Matrix3d mag_matrix = Eigen::Matrix3d::Identity();
};

// Not thread-safe (its noise generator has state): one per simulated sensor.
class synthetic_imu {
 public:
  explicit synthetic_imu(const synthetic_imu_settings& settings = {});

  // The reading for state at sensor time t with sequence number seq. Button edges are left to
  // the receiver (sample_checker computes them).
  mar_imu_sample read(const motion_state& state, double t, uint64_t seq);

 private:
  Eigen::Vector3d noise(double sigma);

  synthetic_imu_settings settings_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace marionette::sensor
