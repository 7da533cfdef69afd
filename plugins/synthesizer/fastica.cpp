#include "fastica.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace marionette::synthesizer {

Eigen::MatrixXd fastica_model::reconstruct(const Eigen::MatrixXd& c) const {
  return (mixing * c).colwise() + mean;
}

Eigen::VectorXd fastica_centre(const Eigen::MatrixXd& data, Eigen::MatrixXd& centred) {
  const Eigen::VectorXd mean = data.rowwise().mean();  // E{m}
  centred = data.colwise() - mean;
  return mean;
}

int fastica_whiten(const Eigen::MatrixXd& x, const fastica_settings& s, Eigen::MatrixXd& whitening,
                   Eigen::MatrixXd& dewhitening) {
  const Eigen::Index n = x.rows();
  const double samples = static_cast<double>(x.cols());
  const Eigen::MatrixXd covariance = (x * x.transpose()) / samples;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(covariance);
  // Eigen sorts ascending; take them largest first.
  const Eigen::VectorXd values = eig.eigenvalues().reverse();
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  const double largest = values(0);
  if (!(largest > 0.0)) throw std::invalid_argument("the data have no variance");
  int usable = 0;
  while (usable < n && values(usable) > s.degenerate_eigenvalue * largest) ++usable;
  int k = usable;
  if (s.max_reconstruction_error > 0.0 || s.min_variance_fraction > 0.0) {
    const double total = values.head(usable).sum();
    for (k = 1; k < usable; ++k) {
      bool ok = values.head(k).sum() >= s.min_variance_fraction * total;
      if (ok && s.max_reconstruction_error > 0.0) {
        // Error of the k-component reconstruction on every sample: x - E_k E_k^T x.
        const Eigen::MatrixXd ek = vectors.leftCols(k);
        const double err = (x - ek * (ek.transpose() * x)).cwiseAbs().maxCoeff();
        ok = err <= s.max_reconstruction_error;
      }
      if (ok) break;
    }
  }
  if (s.max_components > 0) k = std::min(k, s.max_components);
  const Eigen::MatrixXd ek = vectors.leftCols(k);
  const Eigen::VectorXd d = values.head(k);
  whitening = d.cwiseSqrt().cwiseInverse().asDiagonal() * ek.transpose();  // D^-1/2 E^T
  dewhitening = ek * d.cwiseSqrt().asDiagonal();                           // P = E D^1/2
  return k;
}

Eigen::MatrixXd fastica_symmetric_decorrelation(const Eigen::MatrixXd& w) {
  // W <- (W W^T)^-1/2 W
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(w * w.transpose());
  const Eigen::VectorXd inv_sqrt = eig.eigenvalues().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  return eig.eigenvectors() * inv_sqrt.asDiagonal() * eig.eigenvectors().transpose() * w;
}

Eigen::MatrixXd fastica_start_matrix(int k, std::uint64_t seed) {
  // splitmix64 + Box-Muller: the same numbers on every platform and standard library.
  std::uint64_t state = seed;
  auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  auto uniform = [&] { return (static_cast<double>(next() >> 11) + 0.5) * (1.0 / 9007199254740992.0); };
  Eigen::MatrixXd w(k, k);
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    const double u1 = uniform(), u2 = uniform();
    w.data()[i] = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
  return w;
}

namespace {

// One parallel fixed-point step with G = log cosh: w+ = E{z g(w^T z)} - E{g'(w^T z)} w.
// The k x T products and the nonlinearity, which are nearly all of a fit's time, run in single
// precision, where Eigen vectorises tanh and packs twice the lanes: the iteration only has to land
// within the tolerance (1e-4) of its fixed point, far above float rounding over T samples. The
// decorrelation, the convergence test and the final sources stay in double.
Eigen::MatrixXd fixed_point_step(const Eigen::MatrixXd& w, const Eigen::MatrixXf& z, float a) {
  const float samples = static_cast<float>(z.cols());
  const Eigen::ArrayXXf g = ((w.cast<float>() * z).array() * a).tanh();
  const Eigen::VectorXd g_prime_mean = (a * (1.0f - g.square())).rowwise().mean().matrix().cast<double>();
  const Eigen::MatrixXd gz = ((g.matrix() * z.transpose()) / samples).cast<double>();
  return gz - g_prime_mean.asDiagonal() * w;
}

// Sorts components by mixing-column norm (descending) and fixes each column's sign.
void canonicalise(fastica_model& m) {
  const Eigen::Index k = m.mixing.cols();
  std::vector<Eigen::Index> order(static_cast<size_t>(k));
  std::iota(order.begin(), order.end(), 0);
  const Eigen::VectorXd norms = m.mixing.colwise().norm();
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return norms(a) > norms(b); });
  Eigen::MatrixXd mixing(m.mixing.rows(), k), unmixing(k, m.unmixing.cols()), sources(k, m.sources.cols());
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Index j = order[size_t(i)];
    Eigen::Index arg = 0;
    m.mixing.col(j).cwiseAbs().maxCoeff(&arg);
    const double sign = m.mixing(arg, j) < 0.0 ? -1.0 : 1.0;
    mixing.col(i) = sign * m.mixing.col(j);
    unmixing.row(i) = sign * m.unmixing.row(j);
    sources.row(i) = sign * m.sources.row(j);
  }
  m.mixing = std::move(mixing);
  m.unmixing = std::move(unmixing);
  m.sources = std::move(sources);
}

}  // namespace

fastica_model fit_fastica(const Eigen::MatrixXd& data, const fastica_settings& s) {
  if (data.cols() < 2 || data.rows() < 1) throw std::invalid_argument("FastICA needs at least 2 samples");
  if (!data.allFinite()) throw std::invalid_argument("FastICA input has non-finite values");
  fastica_model m;
  Eigen::MatrixXd x;
  m.mean = fastica_centre(data, x);
  const int k = fastica_whiten(x, s, m.whitening, m.dewhitening);
  const Eigen::MatrixXd z = m.whitening * x;
  const Eigen::MatrixXf z_single = z.cast<float>();
  Eigen::MatrixXd w = fastica_symmetric_decorrelation(fastica_start_matrix(k, s.seed));
  for (m.iterations = 1; m.iterations <= s.max_iterations; ++m.iterations) {
    const Eigen::MatrixXd next =
        fastica_symmetric_decorrelation(fixed_point_step(w, z_single, static_cast<float>(s.alpha)));
    const double change = (1.0 - (next * w.transpose()).diagonal().cwiseAbs().array()).abs().maxCoeff();
    w = next;
    if (change < s.tolerance) {
      m.converged = true;
      break;
    }
  }
  m.iterations = std::min(m.iterations, s.max_iterations);
  m.unmixing = w;
  m.sources = w * z;                         // c(t)
  m.mixing = m.dewhitening * w.transpose();  // P A (W is orthonormal, so A = W^T)
  canonicalise(m);
  return m;
}

}  // namespace marionette::synthesizer
