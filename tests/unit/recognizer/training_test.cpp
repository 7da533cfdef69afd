#include <gtest/gtest.h>

#include "classifier.hpp"
#include "training.hpp"

using namespace marionette::recognizer;

namespace {

// A 1-D example: a ramp of `n` rows scaled by `gain`.
gesture_example ramp(const std::string& id, double gain, std::size_t n = 20) {
  gesture_example e;
  e.id = id;
  e.sample.features = series(1);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = gain * static_cast<double>(i) / static_cast<double>(n - 1);
    e.sample.features.push_back(std::span<const double>(&v, 1), 0.01 * static_cast<double>(i));
  }
  e.sample.duration = e.sample.features.duration();
  return e;
}

}  // namespace

TEST(RecognizerTraining, TemplateIsTheExampleClosestToTheOthers) {
  gesture_class c;
  c.name = "ramp";
  for (double g : {1.0, 1.2, 1.1, 2.0}) {
    std::string id = "g";  // appended: gcc 12 warns falsely (-Wrestrict) on "g" + std::to_string
    id += std::to_string(g);
    c.examples.push_back(ramp(id, g));
  }
  training_settings s;
  s.threshold_rule = "paper";
  train_class(c, s, {});
  ASSERT_EQ(c.templates.size(), 1u);
  EXPECT_EQ(c.examples[c.templates[0]].id, ramp("g" + std::to_string(1.2), 1.2).id);
  // The paper's threshold: mean distance from the template to the other three.
  double sum = 0;
  for (std::size_t e = 0; e < c.examples.size(); ++e)
    if (e != c.templates[0])
      sum += dtw_distance(c.examples[e].sample.features, c.examples[c.templates[0]].sample.features).distance;
  EXPECT_NEAR(c.threshold, sum / 3.0, 1e-12);
  EXPECT_EQ(c.training_distances.size(), 3u);
}

// Retraining after an added example reuses the distances it had and computes the new ones:
// the result is the class trained from scratch.
TEST(RecognizerTraining, AClassThatGainedAnExampleTrainsAsAFreshOne) {
  gesture_class grown;
  grown.name = "ramp";
  training_settings s;
  s.templates = 2;
  for (double g : {1.0, 1.3, 0.8})
    grown.examples.push_back(ramp(std::to_string(g), g, 15 + static_cast<std::size_t>(10 * g)));
  train_class(grown, s, {});
  for (double g : {1.1, 2.0, 0.9}) {
    grown.examples.push_back(ramp(std::to_string(g), g, 15 + static_cast<std::size_t>(10 * g)));
    train_class(grown, s, {});
    gesture_class fresh = grown;
    fresh.distances = {};
    train_class(fresh, s, {});
    EXPECT_EQ(grown.distances.values, fresh.distances.values) << grown.examples.size() << " examples";
    EXPECT_EQ(grown.templates, fresh.templates);
    EXPECT_EQ(grown.training_distances, fresh.training_distances);
    EXPECT_EQ(grown.threshold, fresh.threshold);
  }
  EXPECT_EQ(pairwise_distances(grown.examples, {}), grown.distances.values);
  // An example removed or put in another's place (a new id there) is measured again.
  grown.examples.erase(grown.examples.begin() + 1);
  grown.examples.push_back(ramp("new", 1.7, 21));
  train_class(grown, s, {});
  EXPECT_EQ(pairwise_distances(grown.examples, {}), grown.distances.values);
}

TEST(RecognizerTraining, ThresholdRules) {
  const std::vector<double> d{1.0, 2.0, 3.0};
  training_settings s;
  s.threshold_rule = "paper";
  EXPECT_DOUBLE_EQ(threshold_from_distances(d, s), 2.0);
  s.threshold_rule = "margin";
  s.margin_k = 2.0;
  EXPECT_DOUBLE_EQ(threshold_from_distances(d, s), 4.0);  // mean 2 + 2 * sd 1
  s.threshold_rule = "scaled";
  s.scale = 1.5;
  EXPECT_DOUBLE_EQ(threshold_from_distances(d, s), 4.5);  // 1.5 * max(mean + sd, max) = 1.5 * 3
  EXPECT_TRUE(std::isinf(threshold_from_distances({}, s)));
}

TEST(RecognizerTraining, KMedoidsCoverTwoClusters) {
  gesture_class c;
  c.name = "two";
  for (double g : {1.0, 1.05, 1.1, 5.0, 5.1, 5.2}) c.examples.push_back(ramp(std::to_string(g), g));
  training_settings s;
  s.templates = 2;
  train_class(c, s, {});
  ASSERT_EQ(c.templates.size(), 2u);
  EXPECT_EQ(c.templates[0], 1u);  // 1.05, the middle of the first cluster
  EXPECT_EQ(c.templates[1], 4u);  // 5.1
  s.templates = 0;
  train_class(c, s, {});
  EXPECT_EQ(c.templates.size(), 6u);
}

TEST(RecognizerTraining, NullClassAndAddingAClassLeavesOthersUntouched) {
  std::vector<gesture_class> classes(2);
  classes[0].name = "small";
  classes[1].name = "big";
  for (double g : {1.0, 1.1, 1.2})
    classes[0].examples.push_back(ramp(std::string("s").append(std::to_string(g)), g));
  for (double g : {4.0, 4.2, 4.4})
    classes[1].examples.push_back(ramp(std::string("b").append(std::to_string(g)), g));
  training_settings s;
  for (auto& c : classes) train_class(c, s, {});
  const double small_threshold = classes[0].threshold;
  classifier_settings cs;
  auto r = classify(classes, ramp("q", 1.15).sample.features, cs);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(r.candidates[0].class_index, 0u);
  EXPECT_EQ(r.candidates.size(), 2u);
  // Far from everything: the null class; closed set: the nearest still wins.
  r = classify(classes, ramp("q", 9.0).sample.features, cs);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.candidates[0].class_index, 1u);
  cs.null_class = false;
  EXPECT_TRUE(classify(classes, ramp("q", 9.0).sample.features, cs).accepted);
  classes.push_back({});
  classes[2].name = "huge";
  for (double g : {9.0, 9.5}) classes[2].examples.push_back(ramp("h" + std::to_string(g), g));
  train_class(classes[2], s, {});
  EXPECT_DOUBLE_EQ(classes[0].threshold, small_threshold);
  cs.null_class = true;
  r = classify(classes, ramp("q", 9.2).sample.features, cs);
  ASSERT_TRUE(r.accepted);
  EXPECT_EQ(r.candidates[0].class_index, 2u);
}

TEST(RecognizerTraining, PruningGivesTheSameAnswerAsExhaustiveSearch) {
  std::vector<gesture_class> classes(3);
  for (int c = 0; c < 3; ++c) {
    classes[c].name = std::string("c").append(std::to_string(c));  // not "c" + ...: gcc 12 -Wrestrict
    for (int e = 0; e < 4; ++e)
      classes[c].examples.push_back(ramp(std::to_string(e), 1.0 + c * 2.0 + e * 0.1, 15 + e * 3));
    training_settings s;
    s.templates = 0;
    train_class(classes[c], s, {});
  }
  classifier_settings fast, exhaustive;
  exhaustive.lower_bounds = false;
  for (double g : {0.5, 1.7, 3.3, 6.0}) {
    const auto q = ramp("q", g, 18).sample.features;
    const auto a = classify(classes, q, fast), b = classify(classes, q, exhaustive);
    ASSERT_EQ(a.candidates.size(), b.candidates.size());
    for (std::size_t k = 0; k < a.candidates.size(); ++k) {
      EXPECT_EQ(a.candidates[k].class_index, b.candidates[k].class_index);
      EXPECT_DOUBLE_EQ(a.candidates[k].distance, b.candidates[k].distance);
    }
  }
}

// Template adaptation keeps the user's own examples and only the latest recognitions; the class
// it leaves is the one training from scratch on those examples would give.
TEST(RecognizerTraining, AdaptationKeepsTheUsersExamplesAndOnlyTheLatestRecognitions) {
  training_settings s;
  s.recent_examples = 2;
  gesture_class c;
  c.name = "ramp";
  for (double g : {1.0, 1.1, 1.2}) c.examples.push_back(ramp("user" + std::to_string(c.examples.size()), g));
  train_class(c, s, {});
  for (int k = 0; k < 4; ++k) adopt_recognition(c, ramp("seen" + std::to_string(k), 1.3 + 0.1 * k), s, {});
  std::vector<std::string> ids;
  for (const auto& e : c.examples) ids.push_back(e.id + (e.adapted ? "*" : ""));
  EXPECT_EQ(ids, (std::vector<std::string>{"user0", "user1", "user2", "seen2*", "seen3*"}));
  gesture_class fresh = c;
  fresh.distances = {};
  train_class(fresh, s, {});
  EXPECT_EQ(c.distances.values, fresh.distances.values);
  EXPECT_EQ(c.templates, fresh.templates);
  EXPECT_EQ(c.threshold, fresh.threshold);

  s.recent_examples = 0;  // off: nothing is kept
  adopt_recognition(c, ramp("seen4", 1.7), s, {});
  EXPECT_EQ(c.examples.size(), 5u);
}

// A gesture that drifts a little each time it is made (here: larger each time) stays recognized
// with adaptation; without it, it drifts out of its class's threshold.
TEST(RecognizerTraining, AdaptationFollowsAGestureThatDrifts) {
  auto run = [](std::size_t recent) {
    training_settings s;
    s.templates = 0;
    s.recent_examples = recent;
    std::vector<gesture_class> classes(1);
    classes[0].name = "ramp";
    for (double g : {1.0, 1.05, 1.1}) classes[0].examples.push_back(ramp(std::to_string(g), g));
    train_class(classes[0], s, {});
    classifier_settings cs;
    std::size_t recognized = 0;
    for (int k = 1; k <= 10; ++k) {
      const gesture_example seen = ramp("seen" + std::to_string(k), 1.1 + 0.04 * k);
      const classification r = classify(classes, seen.sample.features, cs);
      if (!r.accepted) continue;
      ++recognized;
      adopt_recognition(classes[0], seen, s, {});
    }
    return recognized;
  };
  EXPECT_EQ(run(3), 10u);
  EXPECT_LT(run(0), 4u);
}

// With one template, a class that adopted several similar recent gestures must not tighten its
// threshold on their nearness to one another: the user's own examples set it, and the adapted
// ones only join the templates.
TEST(RecognizerTraining, AdaptedExamplesAreTemplatesButNotTheThresholdsEvidence) {
  training_settings s;
  s.templates = 1;
  s.recent_examples = 2;
  std::vector<gesture_class> classes(1);
  gesture_class& c = classes[0];
  c.name = "ramp";
  for (double g : {0.9, 1.0, 1.1}) c.examples.push_back(ramp("user" + std::to_string(c.examples.size()), g));
  train_class(c, s, {});
  ASSERT_EQ(c.templates, (std::vector<std::size_t>{1}));
  adopt_recognition(c, ramp("seen0", 1.02), s, {});
  adopt_recognition(c, ramp("seen1", 1.05), s, {});
  EXPECT_EQ(c.templates, (std::vector<std::size_t>{1, 3, 4}));
  EXPECT_EQ(c.training_distances.size(), 3u);  // the user's three examples
  const classification r = classify(classes, ramp("next", 1.08).sample.features, classifier_settings{});
  EXPECT_TRUE(r.accepted) << r.candidates.at(0).distance << " > " << c.threshold;
}

// Adaptation takes only unambiguous recognitions: a gesture about as near two classes stays out.
TEST(RecognizerTraining, AnAmbiguousRecognitionIsNotAdopted) {
  training_settings s;  // defaults: 5 recent examples, ratio 0.8
  EXPECT_TRUE(worth_adopting(0.7, 1.0, s));
  EXPECT_FALSE(worth_adopting(0.9, 1.0, s));
  EXPECT_TRUE(worth_adopting(0.9, dtw_infinity, s));  // one class: nothing to be confused with
  s.recent_examples = 0;
  EXPECT_FALSE(worth_adopting(0.1, 1.0, s));
}

// A class of one user example has no spread to learn a threshold from: adopting a recognition
// does not give it one (the adapted example is no evidence for it).
TEST(RecognizerTraining, AClassOfOneExampleKeepsItsThresholdWhenItAdopts) {
  training_settings s;
  gesture_class c;
  c.name = "ramp";
  c.examples.push_back(ramp("user", 1.0));
  train_class(c, s, {});
  EXPECT_EQ(c.threshold, s.single_example_threshold);
  adopt_recognition(c, ramp("seen", 1.1), s, {});
  EXPECT_EQ(c.templates.size(), 2u);
  EXPECT_EQ(c.threshold, s.single_example_threshold);
  EXPECT_TRUE(c.training_distances.empty());
}

// The evaluation reads a recording's second answer (without its own class, or with the null
// class) off its first; wherever it can, that is the answer a second search gives.
TEST(RecognizerTraining, ReclassifyGivesWhatASecondSearchGives) {
  std::vector<gesture_class> classes(4);
  for (int c = 0; c < 4; ++c) {
    classes[c].name = std::string("c").append(std::to_string(c));
    for (int e = 0; e < 3; ++e)
      classes[c].examples.push_back(ramp(std::to_string(e), 1.0 + c * 0.6 + e * 0.1, 15 + e * 3));
    train_class(classes[c], training_settings{}, {});
  }
  int read_off = 0;
  for (double g : {0.5, 1.3, 1.9, 2.6, 4.0})
    for (std::size_t n : {std::size_t{8}, std::size_t{18}, std::size_t{60}}) {  // 60: beyond the length guard
      const auto q = ramp("q", g, n).sample.features;
      for (bool first_null : {false, true})
        for (std::size_t kept : {std::size_t{1}, std::size_t{3}}) {
          classifier_settings first;
          first.null_class = first_null;
          first.candidates = kept;
          const classification full = classify(classes, q, first);
          for (double ratio : {1.0, 0.8})
            for (long skip = -1; skip < 4; ++skip) {
              classifier_settings s = first;
              s.null_class = true;
              s.max_ratio = ratio;
              const auto known = reclassify(full, s, skip);
              if (!known) continue;
              ++read_off;
              const classification searched = classify(classes, q, s, skip);
              ASSERT_EQ(known->accepted, searched.accepted) << g << " " << n << " skip " << skip;
              if (searched.candidates.empty()) {
                EXPECT_TRUE(known->candidates.empty());
                continue;
              }
              ASSERT_FALSE(known->candidates.empty());
              EXPECT_EQ(known->candidates[0].class_index, searched.candidates[0].class_index);
              EXPECT_DOUBLE_EQ(known->candidates[0].distance, searched.candidates[0].distance);
            }
        }
    }
  EXPECT_GT(read_off, 400) << read_off;  // most of the 600 (540 when written)
}
