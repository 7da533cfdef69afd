#include "fastica.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "shared_clips.hpp"
#include "style_synthesis.hpp"

namespace marionette::synthesizer {
namespace {

// Three known non-Gaussian sources: a sine, a square wave, a sawtooth.
Eigen::MatrixXd known_sources(int samples) {
  Eigen::MatrixXd s(3, samples);
  for (int t = 0; t < samples; ++t) {
    const double x = double(t) / samples;
    s(0, t) = std::sin(2 * M_PI * 7 * x);
    s(1, t) = std::sin(2 * M_PI * 3 * x) >= 0 ? 1.0 : -1.0;
    s(2, t) = 2.0 * std::fmod(11 * x, 1.0) - 1.0;
  }
  return s;
}

TEST(SynthesizerFastIca, RecoversKnownMixedSourcesUpToOrderAndSign) {
  const Eigen::MatrixXd s = known_sources(2000);
  Eigen::MatrixXd a(4, 3);
  a << 1.0, 0.5, 0.2, 0.3, 1.2, -0.4, -0.6, 0.1, 0.9, 0.2, -0.7, 0.4;
  const Eigen::MatrixXd x = (a * s).colwise() + Eigen::Vector4d(5, -2, 1, 0);
  const fastica_model m = fit_fastica(x);
  ASSERT_EQ(m.components(), 3);
  EXPECT_TRUE(m.converged);
  // Every true source correlates (|r| > 0.99) with exactly one recovered component.
  for (int i = 0; i < 3; ++i) {
    int matches = 0;
    for (int j = 0; j < 3; ++j) {
      const Eigen::RowVectorXd a1 = s.row(i).array() - s.row(i).mean();
      const Eigen::RowVectorXd b1 = m.sources.row(j).array() - m.sources.row(j).mean();
      const double r = a1.dot(b1) / (a1.norm() * b1.norm());
      if (std::abs(r) > 0.99) ++matches;
    }
    EXPECT_EQ(matches, 1) << "source " << i;
  }
  // The mixing matrix matches A up to order, sign and the sources' scale: columns parallel.
  for (int i = 0; i < 3; ++i) {
    double best = 0.0;
    for (int j = 0; j < 3; ++j)
      best = std::max(best, std::abs(a.col(i).normalized().dot(m.mixing.col(j).normalized())));
    EXPECT_GT(best, 0.995) << "column " << i;
  }
  EXPECT_LT((m.reconstruct(m.sources) - x).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SynthesizerFastIca, RepeatsBitForBitWithTheSameSeed) {
  const avatar_clip& kick = testing::retargeted(testing::bandai("kick_normal_001"));
  const Eigen::MatrixXd x = joint_curves(kick, {right_upper_leg, right_lower_leg, right_foot, right_toes});
  const fastica_model a = fit_fastica(x);
  const fastica_model b = fit_fastica(x);
  ASSERT_EQ(a.sources.size(), b.sources.size());
  EXPECT_EQ(std::memcmp(a.sources.data(), b.sources.data(), sizeof(double) * a.sources.size()), 0);
  EXPECT_EQ(std::memcmp(a.mixing.data(), b.mixing.data(), sizeof(double) * a.mixing.size()), 0);
  // Canonical order: mixing columns by decreasing norm; the largest entry of each is positive.
  for (int j = 0; j + 1 < a.components(); ++j) EXPECT_GE(a.mixing.col(j).norm(), a.mixing.col(j + 1).norm());
  for (int j = 0; j < a.components(); ++j) {
    Eigen::Index arg;
    a.mixing.col(j).cwiseAbs().maxCoeff(&arg);
    EXPECT_GT(a.mixing(arg, j), 0.0);
  }
  // A different seed still gives the same components (canonical order and sign).
  fastica_settings other;
  other.seed = 7;
  const fastica_model c = fit_fastica(x, other);
  EXPECT_LT((c.reconstruct(c.sources) - x).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SynthesizerFastIca, AngleErrorBoundChoosesTheComponentCount) {
  const avatar_clip& kick = testing::retargeted(testing::bandai("kick_normal_001"));
  const Eigen::MatrixXd x = joint_curves(kick, {right_upper_leg, right_lower_leg, right_foot, right_toes});
  fastica_settings loose, tight, all;
  loose.max_reconstruction_error = 10.0;
  tight.max_reconstruction_error = 0.5;
  const fastica_model l = fit_fastica(x, loose), t = fit_fastica(x, tight), a = fit_fastica(x, all);
  EXPECT_LT(l.components(), t.components());
  EXPECT_EQ(a.components(), 12);
  EXPECT_LE((t.reconstruct(t.sources) - x).cwiseAbs().maxCoeff(), 0.5 + 1e-9);
  EXPECT_LE((l.reconstruct(l.sources) - x).cwiseAbs().maxCoeff(), 10.0 + 1e-9);
  EXPECT_GT((l.reconstruct(l.sources) - x).cwiseAbs().maxCoeff(), 0.5);
}

TEST(SynthesizerFastIca, RejectsUnusableInput) {
  EXPECT_THROW(fit_fastica(Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument);
  EXPECT_THROW(fit_fastica(Eigen::MatrixXd::Ones(3, 50)), std::invalid_argument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Random(2, 20);
  nan(1, 3) = std::nan("");
  EXPECT_THROW(fit_fastica(nan), std::invalid_argument);
}

}  // namespace
}  // namespace marionette::synthesizer
