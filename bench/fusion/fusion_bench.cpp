// Updates per second of the fusion filters on a real BROAD recording, each reported with its ratio
// to a plain gyro integration (q ⊗ exp(ω Δt / 2), normalised) run in the same process.
//   build-fusion/bin/marionette_fusion_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <time.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "broad_csv.hpp"
#include "fusion_engine.hpp"
#include "paper_filter.hpp"
#include "robust_filter.hpp"

namespace mf = marionette::fusion;

namespace {

const mf::broad_recording& recording() {
  static const mf::broad_recording rec =
      mf::read_broad_csv(std::string(MARIONETTE_SHARED_DIR) + "/data/broad/21_undisturbed_fast_combined.csv");
  return rec;
}

// CPU time of this thread: the machine is shared, so wall time would measure the neighbours.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double dt_of(const std::vector<mf::broad_row>& rows, std::size_t i) {
  return i == 0 ? 0.0 : rows[i].t - rows[i - 1].t;
}

// One pass of the baseline over the recording; returns the orientation so it is not optimised out.
mf::quat gyro_integration_pass(const std::vector<mf::broad_row>& rows) {
  mf::quat q;
  for (std::size_t i = 0; i < rows.size(); ++i)
    q = mf::normalized(q * mf::from_rotation_vector(rows[i].gyro, dt_of(rows, i)));
  return q;
}

template <class Pass>
double updates_per_second(Pass&& pass, int repeats) {
  const auto& rows = recording().rows;
  double best = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const double start = cpu_seconds();
    pass();
    const double s = cpu_seconds() - start;
    best = std::max(best, static_cast<double>(rows.size()) / s);
  }
  return best;
}

// The baseline's rate, measured once per process (best of 5 passes).
double baseline_rate() {
  static const double rate = updates_per_second(
      [] {
        const mf::quat q = gyro_integration_pass(recording().rows);
        benchmark::DoNotOptimize(q);
      },
      5);
  return rate;
}

template <class Pass>
void run(benchmark::State& state, Pass&& pass) {
  const auto& rows = recording().rows;
  const double base = baseline_rate();
  double seconds = 0.0;
  for (auto _ : state) {
    const double start = cpu_seconds();
    pass();
    seconds += cpu_seconds() - start;
  }
  const double items = static_cast<double>(rows.size()) * static_cast<double>(state.iterations());
  state.counters["updates_per_s"] = items / seconds;
  state.counters["ratio_to_gyro_integration"] = items / seconds / base;
}

void BM_gyro_integration_baseline(benchmark::State& state) {
  run(state, [] {
    const mf::quat q = gyro_integration_pass(recording().rows);
    benchmark::DoNotOptimize(q);
  });
}

void BM_robust_filter_update(benchmark::State& state) {
  const auto& rows = recording().rows;
  run(state, [&] {
    mf::robust_filter f;
    for (std::size_t i = 0; i < rows.size(); ++i)
      f.update(rows[i].gyro, rows[i].accel, &rows[i].mag, dt_of(rows, i));
    benchmark::DoNotOptimize(f.orientation());
  });
}

void BM_paper_filter_update(benchmark::State& state) {
  const auto& rows = recording().rows;
  run(state, [&] {
    mf::paper_filter f({0.74, 0.0012});
    for (std::size_t i = 0; i < rows.size(); ++i)
      f.update(rows[i].gyro, rows[i].accel, &rows[i].mag, dt_of(rows, i));
    benchmark::DoNotOptimize(f.orientation_enu());
  });
}

// The whole stage's work per sample: preprocessing, filter, Euler angles, gravity removal.
void engine_pass(mf::filter_mode mode) {
  const auto& rows = recording().rows;
  mf::fusion_settings settings;
  settings.mode = mode;
  mf::fusion_engine engine(settings);
  mar_imu_sample in{};
  mar_motion_sample out{};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    in.t = rows[i].t;
    for (int k = 0; k < 3; ++k) {
      in.gyro[k] = rows[i].gyro[k];
      in.accel[k] = rows[i].accel[k];
      in.mag[k] = rows[i].mag[k];
    }
    in.flags = MAR_IMU_HAS_MAG;
    engine.process(in, out);
    benchmark::DoNotOptimize(out);
  }
}

void BM_engine_robust(benchmark::State& state) {
  run(state, [] { engine_pass(mf::filter_mode::robust); });
}
void BM_engine_paper(benchmark::State& state) {
  run(state, [] { engine_pass(mf::filter_mode::paper); });
}

}  // namespace

BENCHMARK(BM_gyro_integration_baseline)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_robust_filter_update)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_paper_filter_update)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_engine_robust)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();
BENCHMARK(BM_engine_paper)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

BENCHMARK_MAIN();
