#include "accel_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "calibration_json.hpp"

namespace marionette::fusion {

accel_calibration_result fit_six_poses(const std::array<vec3, 6>& means, double gravity) {
  accel_calibration_result r;
  r.gravity = gravity;
  // Start: each axis from its up and down poses alone, as if they were exactly along the axis.
  Eigen::Matrix<double, 6, 1> x;  // offset x y z, scale x y z
  for (int i = 0; i < 3; ++i) {
    const double up = means[2 * i][i], down = means[2 * i + 1][i];
    x[i] = 0.5 * (up + down);
    x[3 + i] = up > down ? 2.0 * gravity / (up - down) : 0.0;
  }
  if (!(x.tail<3>().minCoeff() > 0.0)) {
    r.reason = "an axis reads less up than down: the poses are mislabelled or the sensor is broken";
    return r;
  }
  // Newton on f_k = |S (mean_k - offset)|^2 / g^2 - 1 = 0, k = 1..6.
  const double g2 = gravity * gravity;
  bool converged = false;
  for (int iteration = 0; iteration < 50 && !converged; ++iteration) {
    Eigen::Matrix<double, 6, 6> jacobian;
    Eigen::Matrix<double, 6, 1> f;
    for (int k = 0; k < 6; ++k) {
      double sum = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double d = means[k][i] - x[i], s = x[3 + i];
        sum += s * s * d * d;
        jacobian(k, i) = -2.0 * s * s * d / g2;
        jacobian(k, 3 + i) = 2.0 * s * d * d / g2;
      }
      f[k] = sum / g2 - 1.0;
    }
    const Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(jacobian);
    if (!lu.isInvertible()) break;
    const Eigen::Matrix<double, 6, 1> step = lu.solve(-f);
    x += step;
    converged = step.cwiseAbs().maxCoeff() < 1e-12 * (1.0 + x.cwiseAbs().maxCoeff());
  }
  if (!converged || !x.allFinite() || !(x.tail<3>().minCoeff() > 0.0)) {
    r.reason = "the six poses do not determine an offset and scale (are they six different poses?)";
    return r;
  }
  r.offset = {x[0], x[1], x[2]};
  r.matrix = {x[3], 0.0, 0.0, 0.0, x[4], 0.0, 0.0, 0.0, x[5]};
  for (const vec3& m : means)
    r.residual = std::max(r.residual,
                          std::abs(norm(preprocessor::calibrate(m, r.offset, r.matrix)) - gravity) / gravity);
  r.ok = true;
  return r;
}

accel_calibration::accel_calibration(const accel_calibration_settings& settings)
    : settings_(settings), rest_(settings.rest) {
  result_.gravity = settings_.gravity;
}

int accel_calibration::classify(const vec3& mean) const {
  int axis = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(mean[i]) > std::abs(mean[axis])) axis = i;
  const double n = norm(mean);
  if (!(n > 0.0) || std::abs(mean[axis]) < std::cos(settings_.max_tilt_deg * deg_to_rad) * n) return -1;
  return 2 * axis + (mean[axis] > 0.0 ? 0 : 1);
}

void accel_calibration::end_stretch() {
  sum_ = {};
  n_ = 0;
  stretch_ = 0.0;
  current_ = -1;
  counted_unaligned_ = false;
}

calibration_state accel_calibration::add(const mar_imu_sample& s) {
  if (state_ == calibration_state::done || state_ == calibration_state::failed) return state_;
  const double dt = rest_.update(s);
  elapsed_ += dt;
  if (!rest_.at_rest()) {
    end_stretch();
    state_ = calibration_state::waiting_for_rest;
  } else {
    sum_ = sum_ + vec3{s.accel[0], s.accel[1], s.accel[2]};
    if (n_++ > 0) stretch_ += dt;
    state_ = calibration_state::collecting;
    if (stretch_ >= settings_.pose_seconds) {
      const vec3 mean = (1.0 / static_cast<double>(n_)) * sum_;
      const int pose = classify(mean);
      if (pose >= 0) {
        poses_[static_cast<std::size_t>(pose)] = {true, mean, stretch_, n_};
      } else if (!counted_unaligned_) {
        ++unaligned_;
        counted_unaligned_ = true;
      }
      current_ = pose;
      if (missing().empty()) {
        finish();
        return state_;
      }
    }
  }
  if (settings_.timeout > 0.0 && elapsed_ >= settings_.timeout) {
    finish();
    if (state_ != calibration_state::done) {
      state_ = calibration_state::failed;
      result_.reason = fmt::format("timed out after {:g} s: {}", settings_.timeout, result_.reason);
    }
  }
  return state_;
}

std::vector<std::string> accel_calibration::missing() const {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < poses_.size(); ++i)
    if (!poses_[i].captured) names.emplace_back(accel_pose_names[i]);
  return names;
}

double accel_calibration::progress() const {
  if (state_ == calibration_state::done) return 1.0;
  return static_cast<double>(poses_.size() - missing().size()) / static_cast<double>(poses_.size());
}

const accel_calibration_result& accel_calibration::finish() {
  if (state_ == calibration_state::done || state_ == calibration_state::failed) return result_;
  const std::vector<std::string> absent = missing();
  if (!absent.empty()) {
    result_ = {};
    std::string list;
    for (const std::string& name : absent) list += (list.empty() ? "" : ", ") + name;
    result_.reason = fmt::format("missing poses: {} (hold the sensor still with that axis up for {:g} s)",
                                 list, settings_.pose_seconds);
  } else {
    std::array<vec3, 6> means;
    for (std::size_t i = 0; i < 6; ++i) means[i] = poses_[i].mean;
    result_ = fit_six_poses(means, settings_.gravity);
    if (result_.ok && result_.residual > settings_.max_residual) {
      result_.ok = false;
      result_.reason =
          fmt::format("the poses disagree: |a| is off g by {:.2f} % after the fit (at most {:.2f} %)",
                      100.0 * result_.residual, 100.0 * settings_.max_residual);
    }
  }
  result_.gravity = settings_.gravity;
  result_.poses = poses_;
  result_.missing = absent;
  state_ = result_.ok ? calibration_state::done : calibration_state::failed;
  return result_;
}

void accel_calibration::reset() {
  rest_.reset();
  state_ = calibration_state::waiting_for_rest;
  poses_ = {};
  result_ = {};
  result_.gravity = settings_.gravity;
  elapsed_ = 0.0;
  unaligned_ = 0;
  end_stretch();
}

nlohmann::json accel_calibration_result::to_json() const {
  nlohmann::json j = {{"ok", ok}, {"reason", reason}};
  if (ok)
    j["calibration"] = {{"accel_offset", vec3_json(offset)}, {"accel_matrix", matrix_rows_json(matrix)}};
  nlohmann::json poses_json = nlohmann::json::object();
  for (std::size_t i = 0; i < poses.size(); ++i)
    if (poses[i].captured)
      poses_json[accel_pose_names[i]] = {
          {"mean", vec3_json(poses[i].mean)}, {"seconds", poses[i].seconds}, {"samples", poses[i].samples}};
  j["quality"] = {
      {"residual", number_json(residual)}, {"gravity", gravity}, {"missing", missing}, {"poses", poses_json}};
  return j;
}

}  // namespace marionette::fusion
