#include "ellipsoid_fit.hpp"

#include "calibration_json.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace marionette::fusion {

namespace ellipsoid_fit_detail {

// x^T A x + 2 b^T x + d = 0
struct quadric {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  double d;
};

// The algebraic least-squares quadric: the unit parameter vector p minimising |D p|, with D's rows
// [x^2 y^2 z^2 2xy 2xz 2yz 2x 2y 2z 1], i.e. the eigenvector of D^T D with the smallest eigenvalue.
// The samples are centred and scaled first so that the ten columns have comparable sizes.
quadric fit_quadric(const std::vector<vec3>& raw, const Eigen::Vector3d& mean, double scale) {
  using mat10 = Eigen::Matrix<double, 10, 10>;
  using vec10 = Eigen::Matrix<double, 10, 1>;
  mat10 scatter = mat10::Zero();
  for (const vec3& v : raw) {
    const Eigen::Vector3d y = (Eigen::Vector3d(v[0], v[1], v[2]) - mean) / scale;
    vec10 r;
    r << y.x() * y.x(), y.y() * y.y(), y.z() * y.z(), 2 * y.x() * y.y(), 2 * y.x() * y.z(), 2 * y.y() * y.z(),
        2 * y.x(), 2 * y.y(), 2 * y.z(), 1.0;
    scatter.selfadjointView<Eigen::Lower>().rankUpdate(r);
  }
  const Eigen::SelfAdjointEigenSolver<mat10> solver(scatter.selfadjointView<Eigen::Lower>());
  const vec10 p = solver.eigenvectors().col(0);
  quadric q;
  q.a << p[0], p[3], p[4], p[3], p[1], p[5], p[4], p[5], p[2];
  q.b << p[6], p[7], p[8];
  q.d = p[9];
  return q;
}

vec3 midrange(const std::vector<vec3>& raw) {
  vec3 lo = raw.front(), hi = raw.front();
  for (const vec3& v : raw)
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], v[i]);
      hi[i] = std::max(hi[i], v[i]);
    }
  return 0.5 * (lo + hi);
}

std::string percent(double fraction) { return fmt::format("{:.0f} %", 100.0 * fraction); }

}  // namespace ellipsoid_fit_detail

double direction_coverage(const std::vector<vec3>& samples, const vec3& centre) {
  sphere_coverage bins;
  for (const vec3& v : samples) bins.add(v - centre);
  return bins.fraction();
}

ellipsoid_fit_result fit_ellipsoid(const std::vector<vec3>& raw, const ellipsoid_fit_settings& settings) {
  namespace detail = ellipsoid_fit_detail;
  ellipsoid_fit_result r;
  r.samples = raw.size();
  if (raw.size() < settings.min_samples || raw.size() < 10) {
    r.reason = fmt::format("too few samples: {} (at least {} needed)", raw.size(),
                           std::max<std::size_t>(settings.min_samples, 10));
    return r;
  }
  for (const vec3& v : raw)
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) {
      r.reason = "a sample is not a finite number";
      return r;
    }
  const auto refuse_coverage = [&] {
    r.reason = fmt::format(
        "the samples cover {} of the sphere (at least {} needed): turn the sensor through more orientations",
        detail::percent(r.coverage), detail::percent(settings.min_coverage));
    return r;
  };

  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const vec3& v : raw) mean += Eigen::Vector3d(v[0], v[1], v[2]);
  mean /= static_cast<double>(raw.size());
  double spread = 0.0;
  for (const vec3& v : raw) spread += (Eigen::Vector3d(v[0], v[1], v[2]) - mean).squaredNorm();
  const double scale = std::sqrt(spread / static_cast<double>(raw.size()));
  if (!(scale > 0.0)) {
    r.coverage = 0.0;
    return refuse_coverage();
  }
  detail::quadric q = detail::fit_quadric(raw, mean, scale);

  // An ellipsoid: A definite (made positive), and the centred constant k > 0 in
  // (y - c)^T A (y - c) = k.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> a_eig(q.a);
  if (a_eig.eigenvalues()[2] < 0.0) {
    q.a = -q.a;
    q.b = -q.b;
    q.d = -q.d;
    a_eig.compute(q.a);
  }
  const Eigen::Vector3d lambda = a_eig.eigenvalues();
  const double tiny = 1e-12 * lambda.cwiseAbs().maxCoeff();
  bool is_ellipsoid = lambda[0] > tiny;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double k = 0.0;
  if (is_ellipsoid) {
    c = -q.a.ldlt().solve(q.b);
    k = c.dot(q.a * c) - q.d;
    is_ellipsoid = k > 0.0 && std::isfinite(k);
  }
  if (!is_ellipsoid) {
    // A poor coverage is the likelier cause (a flat or narrow cloud fits many quadrics), and the
    // one to tell the user about.
    r.coverage = direction_coverage(raw, detail::midrange(raw));
    if (r.coverage < settings.min_coverage) return refuse_coverage();
    r.reason = "the samples do not lie on an ellipsoid: keep the sensor away from iron, magnets and cables";
    return r;
  }

  // Radii in uT; Q = A / (k scale^2) in raw units, M = R Q^(1/2) with R their geometric mean.
  const Eigen::Vector3d q_eigen = lambda / (k * scale * scale);
  const Eigen::Vector3d radii = q_eigen.cwiseSqrt().cwiseInverse();
  const double field = std::cbrt(radii.prod());
  const Eigen::Matrix3d m_eigen =
      field * a_eig.eigenvectors() * q_eigen.cwiseSqrt().asDiagonal() * a_eig.eigenvectors().transpose();
  const Eigen::Vector3d centre = mean + scale * c;
  r.ellipsoid = true;
  r.offset = {centre.x(), centre.y(), centre.z()};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.matrix[3 * i + j] = 0.5 * (m_eigen(i, j) + m_eigen(j, i));
  r.field_ut = field;
  r.axis_ratio = radii.maxCoeff() / radii.minCoeff();

  // Coverage from the raw directions: through a degenerate fit's matrix (a flat cloud fits a
  // needle-like ellipsoid) the noise across the cloud would be magnified into every direction.
  sphere_coverage bins;
  double sum_sq = 0.0;
  for (const vec3& v : raw) {
    bins.add(v - r.offset);
    const double e = (norm(preprocessor::calibrate(v, r.offset, r.matrix)) - field) / field;
    sum_sq += e * e;
  }
  r.coverage = bins.fraction();
  r.residual = std::sqrt(sum_sq / static_cast<double>(raw.size()));

  if (r.coverage < settings.min_coverage) return refuse_coverage();
  if (r.axis_ratio > settings.max_axis_ratio) {
    r.reason = fmt::format(
        "the ellipsoid is too elongated (axis ratio {:.2f}, at most {:.2f}): did a magnet or iron move with "
        "the "
        "sensor?",
        r.axis_ratio, settings.max_axis_ratio);
    return r;
  }
  if (field < settings.min_field_ut || field > settings.max_field_ut) {
    r.reason = fmt::format("the field is {:.1f} uT, outside {:g}..{:g} uT (the Earth's is 25..65 uT)", field,
                           settings.min_field_ut, settings.max_field_ut);
    return r;
  }
  if (r.residual > settings.max_residual) {
    r.reason = fmt::format(
        "the samples deviate from the ellipsoid by {:.1f} % RMS (at most {:.1f} %): the field changed while "
        "collecting",
        100.0 * r.residual, 100.0 * settings.max_residual);
    return r;
  }
  r.ok = true;
  return r;
}

nlohmann::json ellipsoid_fit_result::to_json() const {
  nlohmann::json j = {{"ok", ok}, {"reason", reason}};
  if (ok) {
    j["calibration"] = {{"mag_offset", vec3_json(offset)}, {"mag_matrix", matrix_rows_json(matrix)}};
  }
  j["quality"] = {
      {"ellipsoid", ellipsoid}, {"field_ut", number_json(field_ut)},     {"residual", number_json(residual)},
      {"coverage", coverage},   {"axis_ratio", number_json(axis_ratio)}, {"samples", samples}};
  return j;
}

}  // namespace marionette::fusion
