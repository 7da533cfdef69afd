// The cost of one template edit on the pipeline thread: the store's file serialised whole (the
// baseline) against the template file that keeps each example's text, on the demo set and on four
// copies of it; and the retraining of the edited class from scratch (the baseline) against reusing
// the distances it had. Disk time (write, fsync) is not in it.
#include <benchmark/benchmark.h>

#include "template_store.hpp"
#include "training.hpp"

using namespace marionette::recognizer;

namespace {

constexpr std::size_t demo_dims = 9;

// The demo set (3 classes of 5 examples), `copies` times under distinct names.
std::vector<gesture_class> demo_set(std::size_t copies) {
  const auto demo = load_store(MARIONETTE_DEMO_DIR "/templates.json", demo_dims);
  std::vector<gesture_class> out;
  for (std::size_t k = 0; k < copies; ++k)
    for (auto c : demo) {
      c.name.append("-").append(std::to_string(k));
      out.push_back(std::move(c));
    }
  return out;
}

// Each iteration is one edit: a new example (a new id) at the end of the first class.
void add_new_example(std::vector<gesture_class>& classes, std::size_t k) {
  auto& examples = classes.front().examples;
  if (k > 0) examples.pop_back();
  examples.push_back(examples.front());
  examples.back().id = std::string("new").append(std::to_string(k));
}

void BM_edit_serialises_the_whole_set(benchmark::State& state) {
  auto classes = demo_set(static_cast<std::size_t>(state.range(0)));
  std::size_t k = 0, bytes = 0;
  for (auto _ : state) {
    add_new_example(classes, k++);
    const std::string text = store_to_json(classes, demo_dims).dump();
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["file_bytes"] = static_cast<double>(bytes);
}

void BM_edit_with_kept_example_text(benchmark::State& state) {
  auto classes = demo_set(static_cast<std::size_t>(state.range(0)));
  template_file file({}, demo_dims);
  (void)file.text(classes);  // as the stage does at start
  std::size_t k = 0, bytes = 0;
  for (auto _ : state) {
    add_new_example(classes, k++);
    const std::string text = file.text(classes);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["file_bytes"] = static_cast<double>(bytes);
}

// The retraining of the edited class, which every edit also costs: from scratch (the baseline)
// and reusing the distances between the examples it had (state.range(0) of them before the edit).
void retrain_after_edit(benchmark::State& state, bool reuse) {
  auto classes = demo_set(1);
  auto& c = classes.front();
  while (c.examples.size() < static_cast<std::size_t>(state.range(0))) {
    c.examples.push_back(c.examples[c.examples.size() % 5]);
    c.examples.back().id = std::string("copy").append(std::to_string(c.examples.size()));
  }
  const training_settings training;
  const dtw_settings dtw;
  train_class(c, training, dtw);
  std::size_t k = 0;
  for (auto _ : state) {
    add_new_example(classes, k++);
    if (!reuse) c.distances = {};
    train_class(c, training, dtw);
    benchmark::DoNotOptimize(c.threshold);
  }
}
void BM_edit_retrains_the_class_from_scratch(benchmark::State& state) { retrain_after_edit(state, false); }
void BM_edit_retrains_the_class_reusing_distances(benchmark::State& state) {
  retrain_after_edit(state, true);
}

// Template adaptation in its steady state: a class of the user's 5 examples and state.range(0)
// recent ones takes one more recognition and drops its oldest, all templates (what
// docs/recognizer.md measures). Baseline: the same class trained from scratch after the change.
void adopt_recognition_into_full_class(benchmark::State& state, bool reuse) {
  auto classes = demo_set(1);
  auto& c = classes.front();
  training_settings training;
  training.templates = 0;
  training.recent_examples = static_cast<std::size_t>(state.range(0));
  const dtw_settings dtw;
  train_class(c, training, dtw);
  std::size_t k = 0;
  const auto adopt_one = [&] {
    gesture_example seen = c.examples[k % 5];
    seen.id = std::string("seen").append(std::to_string(k++));
    adopt_recognition(c, std::move(seen), training, dtw);
  };
  while (k < training.recent_examples) adopt_one();
  for (auto _ : state) {
    if (!reuse) c.distances = {};
    adopt_one();
    benchmark::DoNotOptimize(c.threshold);
  }
}
void BM_adopt_recognition_training_from_scratch(benchmark::State& state) {
  adopt_recognition_into_full_class(state, false);
}
void BM_adopt_recognition_reusing_distances(benchmark::State& state) {
  adopt_recognition_into_full_class(state, true);
}

}  // namespace

BENCHMARK(BM_adopt_recognition_training_from_scratch)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_adopt_recognition_reusing_distances)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_edit_serialises_the_whole_set)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_edit_with_kept_example_text)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_edit_retrains_the_class_from_scratch)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_edit_retrains_the_class_reusing_distances)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);
