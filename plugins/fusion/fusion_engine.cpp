#include "fusion_engine.hpp"

#include <cmath>

#include "gravity_removal.hpp"

namespace marionette::fusion {

fusion_engine::fusion_engine(const fusion_settings& settings)
    : settings_(settings), preprocess_(settings.preprocess) {
  if (settings_.mode == filter_mode::robust) {
    robust_ = std::make_unique<robust_filter>(settings_.robust);
  } else {
    paper_ = std::make_unique<paper_filter>(settings_.paper);
    paper_rest_ = std::make_unique<rest_detector>(settings_.robust);
    paper_rest_->set_period(robust_filter::nominal_period);
  }
}

void fusion_engine::process(const mar_imu_sample& in, mar_motion_sample& out) {
  const double dt = have_t_ ? in.t - last_t_ : 0.0;
  last_t_ = in.t;
  have_t_ = true;
  ++samples_;

  vec3 gyro{in.gyro[0], in.gyro[1], in.gyro[2]};
  vec3 accel{in.accel[0], in.accel[1], in.accel[2]};
  vec3 mag{in.mag[0], in.mag[1], in.mag[2]};
  const bool has_mag = settings_.use_mag && (in.flags & MAR_IMU_HAS_MAG) != 0 && std::isfinite(mag[0]) &&
                       std::isfinite(mag[1]) && std::isfinite(mag[2]);
  const double temperature = (in.flags & MAR_IMU_HAS_TEMPERATURE) ? in.temperature : std::nan("");
  preprocess_.process(gyro, accel, mag, has_mag, temperature, dt);

  uint32_t flags = 0;
  quat q;
  if (robust_) {
    robust_->update(gyro, accel, has_mag ? &mag : nullptr, dt);
    q = robust_->orientation();
    if (robust_->at_rest()) flags |= MAR_MOTION_REST;
    if (robust_->mag_used()) flags |= MAR_MOTION_MAG_USED;
    if (has_mag && robust_->mag_disturbed()) flags |= MAR_MOTION_MAG_DISTURBED;
  } else {
    paper_->update(gyro, accel, has_mag ? &mag : nullptr, dt);
    q = paper_->orientation_enu();
    if (paper_period_.update(dt)) paper_rest_->set_period(paper_period_.period());
    paper_rest_->update_gyro(gyro);
    paper_rest_->update_accel(accel, dt > 0.0 ? dt : 0.0);
    if (paper_rest_->at_rest()) flags |= MAR_MOTION_REST;
    if (has_mag && settings_.paper.kp > 0.0) flags |= MAR_MOTION_MAG_USED;
  }

  out.t = in.t;
  out.imu = in;
  for (int i = 0; i < 3; ++i) {
    out.imu.gyro[i] = gyro[i];
    out.imu.accel[i] = accel[i];
    out.imu.mag[i] = has_mag ? mag[i] : in.mag[i];
  }
  out.q[0] = q.w;
  out.q[1] = q.x;
  out.q[2] = q.y;
  out.q[3] = q.z;
  const vec3 euler = to_euler(q);
  const vec3 lin_e = linear_acceleration_earth(q, accel, settings_.gravity);
  const vec3 lin_b = linear_acceleration_body(q, accel, settings_.gravity);
  const vec3 bias = gyro_bias();
  for (int i = 0; i < 3; ++i) {
    out.euler[i] = euler[i];
    out.linear_accel[i] = lin_e[i];
    out.linear_accel_body[i] = lin_b[i];
    out.gyro_bias[i] = bias[i];
  }
  out.flags = flags;
}

quat fusion_engine::orientation() const {
  return robust_ ? robust_->orientation() : paper_->orientation_enu();
}

vec3 fusion_engine::gyro_bias() const {
  if (robust_) return robust_->gyro_bias();
  return -settings_.paper.ki * paper_->integral();
}

double fusion_engine::gyro_bias_sigma() const { return robust_ ? robust_->gyro_bias_sigma() : 0.0; }

void fusion_engine::restore_gyro_bias(const vec3& bias, double sigma) {
  if (robust_) robust_->restore_gyro_bias(bias, sigma);
}

void fusion_engine::reset(bool keep_gyro_bias) {
  preprocess_.reset();
  if (robust_) robust_->reset(keep_gyro_bias);
  if (paper_) paper_->reset();
  if (paper_rest_) paper_rest_->reset();
  paper_period_.reset();
  have_t_ = false;
}

}  // namespace marionette::fusion
