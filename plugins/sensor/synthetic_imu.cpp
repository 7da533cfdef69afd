#include "sensor/synthetic_imu.hpp"

namespace marionette::sensor {

synthetic_imu::synthetic_imu(const synthetic_imu_settings& settings)
    : settings_(settings), rng_(settings.seed) {}

Eigen::Vector3d synthetic_imu::noise(double sigma) {
  if (sigma == 0.0) return Eigen::Vector3d::Zero();
  // One draw per statement: the order of a call's arguments is up to the compiler, and a seed
  // must give the same readings from g++ and clang++.
  const double x = normal_(rng_);
  const double y = normal_(rng_);
  const double z = normal_(rng_);
  return Eigen::Vector3d(x, y, z) * sigma;
}

mar_imu_sample synthetic_imu::read(const motion_state& state, double t, uint64_t seq) {
  const Eigen::Matrix3d earth_to_body = state.q.toRotationMatrix().transpose();
  // Gyro: body angular rate + bias + noise.
  const Eigen::Vector3d gyro = state.angular_velocity + settings_.gyro_bias + noise(settings_.gyro_noise);
  // Accelerometer: specific force f = a - g with g = (0, 0, -gravity), so at rest it reads
  // +gravity on the axis that points up.
  const Eigen::Vector3d specific_force = state.acceleration + Eigen::Vector3d(0.0, 0.0, settings_.gravity);
  const Eigen::Vector3d accel = settings_.accel_scale.cwiseProduct(earth_to_body * specific_force) +
                                settings_.accel_bias + noise(settings_.accel_noise);
  // Magnetometer: the earth's field seen from the sensor, through soft and hard iron.
  const Eigen::Vector3d mag = settings_.mag_matrix * (earth_to_body * settings_.earth_field) +
                              settings_.mag_offset + noise(settings_.mag_noise);

  mar_imu_sample s{};
  s.t = t;
  s.seq = seq;
  for (int i = 0; i < 3; ++i) {
    s.gyro[i] = gyro[i];
    s.accel[i] = accel[i];
    s.mag[i] = mag[i];
  }
  s.temperature = settings_.temperature;
  s.buttons = state.button ? MAR_BUTTON_GESTURE : 0u;
  s.flags = MAR_IMU_HAS_MAG | MAR_IMU_HAS_TEMPERATURE;
  return s;
}

}  // namespace marionette::sensor
