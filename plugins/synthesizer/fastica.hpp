// FastICA (paper 5.2, eq 21 and 22): m(t) = E{m} + P A c(t).
//
// Steps, one function each: centre (E{m}), PCA whitening with the number of components chosen by
// an angle-error bound (P), the parallel (symmetric) fixed-point iteration with the logcosh
// contrast (A), and a canonical order and sign of the components so that a fit repeats bit for
// bit: components sorted by the norm of their mixing column (largest first), each column's
// largest entry made positive. The random start comes from a fixed seed through a generator
// whose output does not depend on the standard library. Values; thread-safe.
#pragma once

#include <Eigen/Dense>

#include <cstdint>

namespace marionette::synthesizer {

struct fastica_settings {
  // PCA: keep the fewest components whose reconstruction error is at most this, in the data's
  // units (degrees for joint curves), on every sample; 0 keeps every non-degenerate component.
  double max_reconstruction_error = 0.0;
  // ...and at least this fraction of the variance (0 = no variance rule).
  double min_variance_fraction = 0.0;
  int max_components = 0;   // 0 = no cap
  double alpha = 1.0;       // logcosh contrast: G(u) = log cosh(alpha u) / alpha
  double tolerance = 1e-4;  // stop when max |1 - |<w_new, w_old>|| is below this (the usual default)
  int max_iterations = 200;
  std::uint64_t seed = 20150214;         // start matrix
  double degenerate_eigenvalue = 1e-10;  // relative to the largest; such directions are dropped
};

struct fastica_model {
  Eigen::VectorXd mean;         // E{m}, one per channel
  Eigen::MatrixXd whitening;    // k x n: z = whitening * (m - mean)
  Eigen::MatrixXd dewhitening;  // n x k: P, so that m - mean ~ P z
  Eigen::MatrixXd unmixing;     // k x k: W, c = W z
  Eigen::MatrixXd mixing;       // n x k: P A, so that m = mean + mixing * c
  Eigen::MatrixXd sources;      // k x T: c(t)
  int iterations = 0;
  bool converged = false;

  int components() const { return static_cast<int>(mixing.cols()); }
  // m(t) = E{m} + P A c(t) for the given components (k x T).
  Eigen::MatrixXd reconstruct(const Eigen::MatrixXd& c) const;
};

// Fits the model to data (n channels x T samples). Throws std::invalid_argument for data with
// fewer than 2 samples, non-finite values, or no variance at all.
fastica_model fit_fastica(const Eigen::MatrixXd& data, const fastica_settings& settings = {});

// The steps, exposed for tests and benchmarks.
Eigen::VectorXd fastica_centre(const Eigen::MatrixXd& data, Eigen::MatrixXd& centred);
int fastica_whiten(const Eigen::MatrixXd& centred, const fastica_settings& settings,
                   Eigen::MatrixXd& whitening, Eigen::MatrixXd& dewhitening);
Eigen::MatrixXd fastica_symmetric_decorrelation(const Eigen::MatrixXd& w);
Eigen::MatrixXd fastica_start_matrix(int k, std::uint64_t seed);

}  // namespace marionette::synthesizer
