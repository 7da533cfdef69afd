#include <gtest/gtest.h>

#include "recording_preparation.hpp"
#include "segmenter.hpp"

using namespace marionette::recognizer;

namespace {

// 100 Hz frames at rest, with motion (linear accel 0.5 g and gyro 60 deg/s) inside the bursts.
struct burst {
  double start, end;
  bool gyro = true, accel = true;
};
std::vector<motion_frame> frames_with(const std::vector<burst>& bursts, double total) {
  std::vector<motion_frame> out;
  for (int i = 0; i * 0.01 <= total + 1e-9; ++i) {
    motion_frame f;
    f.t = i * 0.01;
    f.linear_accel = {0.01, 0.0, 0.0};
    f.gyro = {0.0, 0.01, 0.0};
    for (const auto& b : bursts)
      if (f.t >= b.start - 1e-9 && f.t <= b.end + 1e-9) {
        if (b.accel) f.linear_accel = {0.5 * standard_gravity, 0.0, 0.0};
        if (b.gyro) f.gyro = {0.0, 0.0, 60.0 * 3.14159265358979 / 180.0};
      }
    out.push_back(f);
  }
  return out;
}

}  // namespace

TEST(RecognizerSegmenter, FindsBurstsAtTheirBoundaries) {
  const auto segments = find_segments(frames_with({{0.5, 1.2}, {2.5, 3.0}}, 4.0), {});
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_NEAR(segments[0].start_t, 0.5, 1e-9);
  EXPECT_NEAR(segments[0].end_t, 1.2, 1e-9);
  EXPECT_NEAR(segments[1].start_t, 2.5, 1e-9);
  EXPECT_NEAR(segments[1].end_t, 3.0, 1e-9);
  EXPECT_EQ(segments[0].sub_segments, 1u);
}

TEST(RecognizerSegmenter, MergesBurstsCloserThanTheTemporalThresholdAsSubSegments) {
  // Gap of 0.2 s < merge_gap 0.3 s: one gesture with two sub-segments; 0.5 s: two gestures.
  const auto merged = find_segments(frames_with({{0.5, 1.0}, {1.2, 1.6}}, 3.0), {});
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_NEAR(merged[0].start_t, 0.5, 1e-9);
  EXPECT_NEAR(merged[0].end_t, 1.6, 1e-9);
  EXPECT_EQ(merged[0].sub_segments, 2u);
  EXPECT_EQ(find_segments(frames_with({{0.5, 1.0}, {1.5, 1.9}}, 3.0), {}).size(), 2u);
}

TEST(RecognizerSegmenter, GyroValidatesAccelerationSegments) {
  // An acceleration-only burst (a knock) is not a gesture; with validation off it is.
  const auto frames = frames_with({{0.5, 0.9, false, true}, {2.0, 2.6}}, 3.0);
  const auto validated = find_segments(frames, {});
  ASSERT_EQ(validated.size(), 1u);
  EXPECT_NEAR(validated[0].start_t, 2.0, 1e-9);
  segmentation_settings s;
  s.validate_with_gyro = false;
  EXPECT_EQ(find_segments(frames, s).size(), 2u);
}

TEST(RecognizerSegmenter, ShortBlipsAreDropped) {
  EXPECT_TRUE(find_segments(frames_with({{0.5, 0.55}}, 1.5), {}).empty());
}

TEST(RecognizerSegmenter, ButtonPressStartsAndReleaseEnds) {
  auto frames = frames_with({{1.0, 1.3}, {1.6, 1.8}}, 3.0);
  frames[80].pressed = frames[80].buttons = MAR_BUTTON_GESTURE;  // t = 0.8
  for (int i = 81; i < 220; ++i) frames[i].buttons = MAR_BUTTON_GESTURE;
  frames[220].released = MAR_BUTTON_GESTURE;  // t = 2.2
  segmentation_settings s;
  s.mode = "button";
  const auto segments = find_segments(frames, s);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_NEAR(segments[0].start_t, 0.8, 1e-9);
  EXPECT_NEAR(segments[0].end_t, 2.2, 1e-9);
  EXPECT_TRUE(segments[0].by_button);
  EXPECT_EQ(segments[0].sub_segments, 2u);  // the pause of 0.3 s inside splits it
}

TEST(RecognizerSegmenter, PaddingExtendsTheCutByAFractionOfTheStrokeWithinTheRecording) {
  segmentation_settings s;  // 15 % of the stroke (the default fraction), at most 0.3 s (and merge_gap after)
  s.padding = 0.3;
  // A 1 s stroke gets 0.15 s on both sides; a 4 s one 0.3 s.
  for (auto [start, end, pad] : {std::tuple{1.0, 2.0, 0.15}, std::tuple{1.0, 5.0, 0.3}}) {
    const auto frames = frames_with({{start, end}}, end + 2.0);
    double lead = -1, trail = -1;
    bool cut = false;
    const auto g = gesture_frames(frames, s, nullptr, &cut, &lead, &trail);
    ASSERT_TRUE(cut);
    EXPECT_NEAR(g.front().t, start - pad, 1e-6);
    EXPECT_NEAR(g.back().t, end + pad, 1e-6);
    EXPECT_NEAR(lead, pad, 1e-6);
    EXPECT_NEAR(trail, pad, 1e-6);
  }
  // At the recording's first sample there is nothing before it to add.
  const auto early = frames_with({{0.0, 1.0}}, 3.0);
  double lead = -1, trail = -1;
  const auto g = gesture_frames(early, s, nullptr, nullptr, &lead, &trail);
  EXPECT_DOUBLE_EQ(g.front().t, 0.0);
  EXPECT_DOUBLE_EQ(lead, 0.0);
  EXPECT_NEAR(trail, 0.15, 0.011);  // 15 % of the stroke, on the 10 ms grid
  // Without padding the cut is the stroke.
  s.padding = 0.0;
  const auto bare = gesture_frames(frames_with({{1.0, 2.0}}, 4.0), s);
  EXPECT_NEAR(bare.front().t, 1.0, 1e-6);
  EXPECT_NEAR(bare.back().t, 2.0, 1e-6);
}
