#include <gtest/gtest.h>

#include <random>

#include "dtw.hpp"

using namespace marionette::recognizer;

namespace {

series random_series(std::mt19937& rng, std::size_t n, std::size_t dims) {
  std::normal_distribution<double> noise(0.0, 1.0);
  series s(dims);
  double walk[8] = {};
  for (std::size_t i = 0; i < n; ++i) {
    std::vector<double> row(dims);
    for (std::size_t d = 0; d < dims; ++d) row[d] = walk[d] += noise(rng);
    s.push_back(row, 0.01 * static_cast<double>(i));
  }
  return s;
}

}  // namespace

TEST(RecognizerDtw, FastPathEqualsReferenceOnRandomInputs) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::size_t> len(2, 60), dims(1, 6);
  std::uniform_real_distribution<double> band(0.02, 1.0);
  int finite = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t d = dims(rng);
    const series x = random_series(rng, len(rng), d), y = random_series(rng, len(rng), d);
    dtw_settings s;
    s.band_fraction = band(rng);
    s.max_length_ratio = 3.0;
    const dtw_result ref = dtw_reference(x, y, s), fast = dtw_distance(x, y, s);
    ASSERT_EQ(std::isfinite(ref.distance), std::isfinite(fast.distance)) << "trial " << trial;
    if (!std::isfinite(ref.distance)) continue;
    ++finite;
    EXPECT_DOUBLE_EQ(ref.distance, fast.distance) << "trial " << trial;
    EXPECT_EQ(ref.path_length, fast.path_length);
    EXPECT_GE(ref.path_length, std::max(x.length(), y.length()));  // eq (15)
    EXPECT_LT(ref.path_length, x.length() + y.length());
    // Lower bounds never exceed the distance; abandoning above it changes nothing, below it gives up.
    EXPECT_LE(lower_bound_kim(x, y), ref.distance + 1e-12);
    EXPECT_LE(lower_bound_keogh(x, make_envelope(y, x.length(), s)), ref.distance + 1e-12);
    EXPECT_DOUBLE_EQ(dtw_distance(x, y, s, ref.distance * 1.0001 + 1e-12).distance, ref.distance);
    EXPECT_FALSE(std::isfinite(dtw_distance(x, y, s, ref.distance * 0.5 - 1e-9).distance) &&
                 dtw_distance(x, y, s, ref.distance * 0.5 - 1e-9).distance != ref.distance);
  }
  EXPECT_GT(finite, 200);
}

TEST(RecognizerDtw, IdenticalSeriesHaveZeroDistanceAndShiftedOnesWarp) {
  std::mt19937 rng(3);
  const series x = random_series(rng, 50, 3);
  EXPECT_DOUBLE_EQ(dtw_distance(x, x).distance, 0.0);
  EXPECT_EQ(dtw_distance(x, x).path_length, 50u);
  // y repeats every row of x twice: a warp of x, distance 0 without a band limit on slope 2.
  series y(3);
  for (std::size_t i = 0; i < x.length(); ++i)
    for (int r = 0; r < 2; ++r) y.push_back(x.row(i), 0.0);
  dtw_settings s;
  s.band_fraction = 1.0;
  EXPECT_NEAR(dtw_distance(x, y, s).distance, 0.0, 1e-12);
}

TEST(RecognizerDtw, LengthRatioGuardRefusesVeryDifferentLengths) {
  std::mt19937 rng(5);
  const series x = random_series(rng, 10, 2), y = random_series(rng, 31, 2);
  dtw_settings s;
  s.max_length_ratio = 3.0;
  EXPECT_FALSE(std::isfinite(dtw_distance(x, y, s).distance));
  EXPECT_FALSE(std::isfinite(dtw_reference(x, y, s).distance));
  s.max_length_ratio = 3.1;
  EXPECT_TRUE(std::isfinite(dtw_distance(x, y, s).distance));
}

TEST(RecognizerDtw, OpenEndMatchesTemplatePrefix) {
  std::mt19937 rng(11);
  const series y = random_series(rng, 80, 3);
  series prefix(3);
  for (std::size_t i = 0; i < 40; ++i) prefix.push_back(y.row(i), 0.0);
  const open_end_result r = dtw_open_end(prefix, y);
  EXPECT_DOUBLE_EQ(r.distance, 0.0);
  EXPECT_EQ(r.matched, 40u);
  const open_end_result whole = dtw_open_end(y, y);
  EXPECT_EQ(whole.matched, 80u);
}
