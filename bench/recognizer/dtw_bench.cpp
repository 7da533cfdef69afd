// Comparisons per second: the recognizer's banded DTW against a plain two-row full DTW (the
// baseline, in this file) on 3-D series of length 300; and the live cost per sample with 50
// templates. Run: build-recognizer/bin/marionette_recognizer_bench
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dtw.hpp"
#include "live_recognizer.hpp"
#include "training.hpp"

using namespace marionette::recognizer;

namespace {

series random_walk(std::mt19937& rng, std::size_t n, std::size_t dims) {
  std::normal_distribution<double> step(0.0, 1.0);
  series s(dims);
  std::vector<double> row(dims, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (auto& v : row) v += step(rng);
    s.push_back(row, 0.01 * static_cast<double>(i));
  }
  return s;
}

// The baseline: full matrix, two rows, Euclidean local cost, divided by the path length.
double plain_dtw(const series& x, const series& y) {
  const std::size_t n = x.length(), m = y.length(), d = x.dims;
  std::vector<double> prev(m), cur(m);
  std::vector<std::size_t> prev_len(m), cur_len(m);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      const double c = local_cost(&x.values[i * d], &y.values[j * d], d);
      double best = 0.0;
      std::size_t len = 0;
      if (i > 0 || j > 0) {
        best = std::numeric_limits<double>::infinity();
        if (i > 0 && j > 0 && prev[j - 1] < best) best = prev[j - 1], len = prev_len[j - 1];
        if (i > 0 && prev[j] < best) best = prev[j], len = prev_len[j];
        if (j > 0 && cur[j - 1] < best) best = cur[j - 1], len = cur_len[j - 1];
      }
      cur[j] = c + best;
      cur_len[j] = len + 1;
    }
    std::swap(prev, cur);
    std::swap(prev_len, cur_len);
  }
  return prev[m - 1] / static_cast<double>(prev_len[m - 1]);
}

struct pairs {
  std::vector<series> a, b;
  pairs() {
    std::mt19937 rng(1);
    for (int k = 0; k < 16; ++k) {
      a.push_back(random_walk(rng, 300, 3));
      b.push_back(random_walk(rng, 300, 3));
    }
  }
};
const pairs& data() {
  static const pairs p;
  return p;
}

void BM_plain_two_row_full_dtw(benchmark::State& state) {
  const auto& p = data();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(plain_dtw(p.a[k % 16], p.b[k % 16]));
    ++k;
  }
  state.counters["comparisons_per_second"] =
      benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}

// The recognizer's fast path at a 10 % band (the measure; the stage's default is 20 %).
void BM_band_dtw_10_percent(benchmark::State& state) {
  const auto& p = data();
  dtw_settings settings;
  settings.band_fraction = 0.1;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dtw_distance(p.a[k % 16], p.b[k % 16], settings).distance);
    ++k;
  }
  state.counters["comparisons_per_second"] =
      benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}

// The same at the stage's default band (20 %).
void BM_band_dtw_default_band(benchmark::State& state) {
  const auto& p = data();
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(dtw_distance(p.a[k % 16], p.b[k % 16]).distance);
    ++k;
  }
  state.counters["comparisons_per_second"] =
      benchmark::Counter(static_cast<double>(k), benchmark::Counter::kIsRate);
}

// One live sample with 10 classes of state.range(0) templates each, during a gesture (early
// recognition on): 1 is the paper's template alone, 6 it and five adapted ones (the defaults), 5
// every one of the user's five examples, 10 those and five adapted ones (docs/recognizer.md).
void BM_live_sample_10_classes(benchmark::State& state) {
  const auto per_class = static_cast<int>(state.range(0));
  recognizer_settings s;
  std::mt19937 rng(2);
  std::vector<gesture_class> classes(10);
  for (std::size_t c = 0; c < classes.size(); ++c) {
    classes[c].name = std::string("c").append(std::to_string(c));  // not "c" + ...: gcc 12 -Wrestrict
    for (int e = 0; e < per_class; ++e) {
      gesture_example ex;
      ex.id = std::to_string(e);
      ex.sample.features = random_walk(rng, 120, 9);
      ex.sample.offset.assign(9, 0.0);
      ex.sample.scale.assign(9, 1.0);
      ex.sample.duration = 1.2;
      classes[c].examples.push_back(ex);
    }
    for (int e = 0; e < per_class; ++e) classes[c].templates.push_back(static_cast<std::size_t>(e));
    classes[c].threshold = 1.0;
  }
  live_recognizer live(s, &classes);
  double t = 0.0;
  std::size_t samples = 0;
  std::normal_distribution<double> n(0.0, 1.0);
  for (auto _ : state) {
    motion_frame f;
    f.t = t;
    const double phase = std::fmod(t, 2.0);
    const double g = phase < 1.2 ? 4.0 : 0.0;  // 1.2 s gestures, 0.8 s of rest
    f.linear_accel = {g * n(rng), g * n(rng), g};
    f.gyro = {g, 0.0, 0.0};
    f.euler = {0.0, 0.0, 0.0};
    f.accel = {0.0, 0.0, 9.8};
    benchmark::DoNotOptimize(live.push(f));
    t += 0.01;
    ++samples;
  }
  state.counters["samples_per_second"] =
      benchmark::Counter(static_cast<double>(samples), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_plain_two_row_full_dtw);
BENCHMARK(BM_band_dtw_10_percent);
BENCHMARK(BM_band_dtw_default_band);
BENCHMARK(BM_live_sample_10_classes)->ArgName("templates_per_class")->Arg(1)->Arg(5)->Arg(6)->Arg(10);
BENCHMARK_MAIN();
