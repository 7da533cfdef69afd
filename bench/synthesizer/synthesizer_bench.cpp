// FastICA fit time (12 channels x 400 frames, the kick's right leg) and per-frame synthesis cost,
// each next to a baseline in the same binary: the PCA whitening alone for the fit, sampling the
// unedited clip for the per-frame cost. Report the ratio of the two.
#include <benchmark/benchmark.h>

#include "fastica.hpp"
#include "pose_player.hpp"
#include "retarget.hpp"
#include "style_synthesis.hpp"

namespace marionette::synthesizer {
namespace {

const avatar_clip& kick() {
  static const avatar_clip clip =
      retarget(load_bvh_file(std::string(MARIONETTE_SHARED_DIR) +
                             "/data/bvh/bandai-namco-cc-by-nc/dataset-1_kick_normal_001.bvh"))
          .clip;
  return clip;
}
const std::vector<int> leg{right_upper_leg, right_lower_leg, right_foot, right_toes};

// 12 x 400: the kick's 358 frames followed by its first 42 again.
Eigen::MatrixXd twelve_by_four_hundred() {
  const Eigen::MatrixXd m = joint_curves(kick(), leg);
  Eigen::MatrixXd x(12, 400);
  for (int t = 0; t < 400; ++t) x.col(t) = m.col(t % m.cols());
  return x;
}

void BM_baseline_pca_whitening(benchmark::State& state) {
  const Eigen::MatrixXd x = twelve_by_four_hundred();
  fastica_settings s;
  for (auto _ : state) {
    Eigen::MatrixXd centred, w, d;
    fastica_centre(x, centred);
    benchmark::DoNotOptimize(fastica_whiten(centred, s, w, d));
  }
}
BENCHMARK(BM_baseline_pca_whitening)->Unit(benchmark::kMicrosecond);

void BM_fastica_fit_12x400(benchmark::State& state) {
  const Eigen::MatrixXd x = twelve_by_four_hundred();
  fastica_settings s;
  int iterations = 0;
  for (auto _ : state) {
    const fastica_model m = fit_fastica(x, s);
    iterations = m.iterations;
    benchmark::DoNotOptimize(m.sources.data());
  }
  state.counters["ica_iterations"] = iterations;
}
BENCHMARK(BM_fastica_fit_12x400)->Unit(benchmark::kMicrosecond);

void BM_baseline_sample_clip(benchmark::State& state) {
  const avatar_clip& clip = kick();
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sample_clip(clip, t));
    t = t > clip.duration() ? 0.0 : t + 1.0 / 60.0;
  }
}
BENCHMARK(BM_baseline_sample_clip);

// Per-frame cost of the synthesis: the whole eq 23 synthesis of the clip divided by its frames.
void BM_synthesis_per_frame(benchmark::State& state) {
  const avatar_clip& clip = kick();
  const Eigen::MatrixXd style = joint_curves(kick(), {left_upper_leg, left_lower_leg, left_foot, left_toes});
  const joint_limits limits = limits_from_clips({&clip});
  synthesis_settings s;
  for (auto _ : state) benchmark::DoNotOptimize(synthesize(clip, leg, style, limits, s).motion.frames.data());
  state.SetItemsProcessed(state.iterations() * int64_t(clip.frames.size()));
}
BENCHMARK(BM_synthesis_per_frame)->Unit(benchmark::kMillisecond);

// Per-frame cost of the runtime: the player's pose for one sample while a clip plays.
void BM_player_frame(benchmark::State& state) {
  auto clip = std::make_shared<avatar_clip>(kick());
  pose_player player;
  double t = 0.0;
  for (auto _ : state) {
    if (!player.playing()) player.play(clip, "kick", t, 1.0, false);
    benchmark::DoNotOptimize(player.advance(t));
    t += 1.0 / 60.0;
  }
}
BENCHMARK(BM_player_frame);

}  // namespace
}  // namespace marionette::synthesizer

BENCHMARK_MAIN();
