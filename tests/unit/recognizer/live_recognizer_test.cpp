#include <gtest/gtest.h>

#include "live_recognizer.hpp"
#include "recording_preparation.hpp"
#include "synthetic_gesture.hpp"

using namespace marionette::recognizer;
using recognizer_test::synthetic_gesture;

namespace {

std::vector<gesture_class> trained_classes(const recognizer_settings& s) {
  std::vector<gesture_class> classes;
  const char* names[] = {"circle", "shake", "twist"};
  for (int shape = 0; shape < 3; ++shape) {
    gesture_class c;
    c.name = names[shape];
    // Performed at several speeds and strengths; the medoid is the 1.2 s one.
    const std::pair<double, double> takes[] = {{1.0, 0.9},  {1.2, 1.0}, {1.4, 1.1},
                                               {1.2, 1.05}, {1.1, 1.0}, {1.3, 1.0}};
    for (auto [duration, gain] : takes) {
      std::string id = "e";  // appended, not "e" + ...: gcc 12 warns falsely (-Wrestrict) on that
      id += std::to_string(c.examples.size());
      c.examples.push_back({id, recorded_gesture(synthetic_gesture(shape, duration, gain), s)});
    }
    train_class(c, s.training, s.dtw);
    classes.push_back(std::move(c));
  }
  return classes;
}

std::vector<gesture_report> replay(live_recognizer& live, const std::vector<motion_frame>& frames) {
  std::vector<gesture_report> out;
  for (const auto& f : frames)
    for (auto& r : live.push(f)) out.push_back(std::move(r));
  for (auto& r : live.flush()) out.push_back(std::move(r));
  return out;
}

}  // namespace

TEST(RecognizerLive, EachGestureIsReportedOnceWithTheRightClass) {
  const recognizer_settings s;
  const auto classes = trained_classes(s);
  live_recognizer live(s, &classes);
  auto stream = synthetic_gesture(1, 1.2, 0.95);
  const auto second = synthetic_gesture(2, 1.2, 1.02, stream.back().t + 0.01);
  stream.insert(stream.end(), second.begin(), second.end());
  std::vector<std::string> final_names;
  int starts = 0, ends = 0;
  for (const auto& r : replay(live, stream)) {
    if (r.kind == MAR_GESTURE_START) ++starts;
    if (r.kind == MAR_GESTURE_END) ++ends;
    if (r.kind == MAR_GESTURE_RECOGNIZED || r.kind == MAR_GESTURE_REJECTED) {
      EXPECT_EQ(r.kind, MAR_GESTURE_RECOGNIZED) << r.name << " " << r.distance << " > " << r.threshold;
      final_names.push_back(r.name);
      ASSERT_FALSE(r.candidates.empty());
      EXPECT_EQ(r.candidates[0].name, r.name);
      EXPECT_LE(r.distance, r.threshold);
    }
  }
  EXPECT_EQ(starts, 2);
  EXPECT_EQ(ends, 2);
  EXPECT_EQ(final_names, (std::vector<std::string>{"shake", "twist"}));
}

TEST(RecognizerLive, EarlyRecognitionLeadsWithTheRightClassBeforeTheEnd) {
  const recognizer_settings s;
  const auto classes = trained_classes(s);
  live_recognizer live(s, &classes);
  const auto reports = replay(live, synthetic_gesture(0, 1.2, 1.0));
  double end_t = -1, stroke_end_t = -1;
  std::vector<const gesture_report*> partials;
  for (const auto& r : reports) {
    if (r.kind == MAR_GESTURE_PARTIAL) partials.push_back(&r);
    if (r.kind == MAR_GESTURE_END) {
      end_t = r.t;
      stroke_end_t = r.end_t;
    }
  }
  ASSERT_GE(partials.size(), 3u);
  ASSERT_GT(end_t, 0);
  // Past the middle of the gesture the leader is right, and progress grows.
  const gesture_report* late = nullptr;
  for (const auto* p : partials)
    if (p->progress > 0.6 && late == nullptr) late = p;
  ASSERT_NE(late, nullptr);
  EXPECT_EQ(late->name, "circle");
  EXPECT_LT(late->t, end_t);
  EXPECT_GT(partials.back()->progress, partials.front()->progress);
  // While the motion lasts (up to its last moving sample; partials go on during the merge gap
  // after it), the partial speed follows the template's pace (1x here).
  const gesture_report* moving = nullptr;
  for (const auto* p : partials)
    if (p->progress < 0.99 && p->t <= stroke_end_t) moving = p;
  ASSERT_NE(moving, nullptr);
  EXPECT_NEAR(moving->var.speed, 1.0, 0.15);
}

TEST(RecognizerLive, GestureReplayedFasterReadsItsSpeed) {
  // 0.8 s is faster than any training take (1.0 to 1.4 s): the default 1.3 x mean threshold
  // rejects it; this test is about the speed reading, so it uses the looser max-based rule.
  recognizer_settings s;
  s.training.threshold_rule = "scaled";
  s.training.scale = 1.2;
  const auto classes = trained_classes(s);
  live_recognizer live(s, &classes);
  // The template lasts 1.2 s; the same motion in 0.8 s is 1.5x faster, and 1.3x as strong.
  const auto reports = replay(live, synthetic_gesture(0, 0.8, 1.3));
  const gesture_report* result = nullptr;
  for (const auto& r : reports)
    if (r.kind == MAR_GESTURE_RECOGNIZED || r.kind == MAR_GESTURE_REJECTED) result = &r;
  ASSERT_NE(result, nullptr);
  EXPECT_EQ(result->kind, MAR_GESTURE_RECOGNIZED) << result->distance << " > " << result->threshold;
  EXPECT_EQ(result->name, "circle");
  EXPECT_NEAR(result->var.speed, 1.5, 0.08);
  EXPECT_NEAR(result->var.duration, result->end_t - result->start_t, 1e-9);
  EXPECT_NEAR(result->var.duration, 0.8, 0.15);
  EXPECT_NEAR(result->var.amplitude, 1.3 / 1.025, 0.1);
  EXPECT_NEAR(result->var.orientation[2], 0.0, 0.05);
}

TEST(RecognizerLive, FinishedGestureIsFeaturisedLikeARecordedOne) {
  // The live stream and a recorded example (eval, REST samples) take the same padded cut and the
  // same features, so templates from either match the other.
  recognizer_settings s;
  s.segmentation.padding = 0.3;
  s.features.channels = {{"linear_accel_local", 1.0}, {"gyro", 1.0}, {"tilt", 1.0}};
  const auto classes = trained_classes(s);
  live_recognizer live(s, &classes);
  const auto frames = synthetic_gesture(2, 1.3, 1.0);
  std::shared_ptr<const gesture_sample> live_sample;
  for (const auto& r : replay(live, frames))
    if (r.kind == MAR_GESTURE_END) live_sample = r.sample;
  ASSERT_NE(live_sample, nullptr);
  const gesture_sample recorded = recorded_gesture(frames, s);
  EXPECT_GT(recorded.lead, 0.1);
  EXPECT_DOUBLE_EQ(live_sample->lead, recorded.lead);
  EXPECT_DOUBLE_EQ(live_sample->trail, recorded.trail);
  EXPECT_DOUBLE_EQ(live_sample->duration, recorded.duration);
  ASSERT_EQ(live_sample->features.values.size(), recorded.features.values.size());
  for (std::size_t i = 0; i < recorded.features.values.size(); ++i)
    EXPECT_DOUBLE_EQ(live_sample->features.values[i], recorded.features.values[i]) << i;
}
