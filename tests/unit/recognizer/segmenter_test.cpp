#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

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

TEST(RecognizerSegmenter, ARecordingWithoutRestAtItsEndsIsAWholeGesture) {
  segmentation_settings s;  // merge_gap 0.3 s
  bool cut = true;
  // A 1 s stroke from 0.25 s to 1.25 s of a 1.5 s recording: less rest at both ends than a pause
  // that would end a gesture, so it is the gesture as its maker cut it, kept whole (the thresholds
  // and 0.15 s of padding would have cut 0.1 s off each end).
  const auto whole = frames_with({{0.25, 1.25}}, 1.5);
  EXPECT_EQ(gesture_frames(whole, s, nullptr, &cut).size(), whole.size());
  EXPECT_FALSE(cut);
  // Rest after the stroke: a window, cut at both ends by the thresholds plus padding.
  const auto windowed = gesture_frames(frames_with({{0.2, 1.5}}, 3.0), s, nullptr, &cut);
  EXPECT_TRUE(cut);
  EXPECT_NEAR(windowed.front().t, 0.2 - 0.195, 0.011);
  EXPECT_NEAR(windowed.back().t, 1.5 + 0.195, 0.011);
  // With a shorter temporal threshold the same 0.25 s are rest, and the stroke is cut.
  s.merge_gap = 0.2;
  EXPECT_NEAR(gesture_frames(whole, s, nullptr, &cut).front().t, 0.25 - 0.15, 0.011);
  EXPECT_TRUE(cut);
}

TEST(RecognizerSegmenter, WithoutFusionTheAccelerometerAloneSeesATurn) {
  // An accelerometer-only recording (no linear acceleration, no gyro): held still for 1 s, turned
  // by 90 degrees over 0.6 s (gravity moves from z to x; its magnitude does not change), held
  // again. The accelerometer reads 6 % high throughout, as a phone's may: a scale error is not
  // motion.
  std::vector<motion_frame> frames;
  for (int i = 0; i <= 300; ++i) {
    motion_frame f;
    f.t = i * 0.01;
    const double angle = std::clamp((f.t - 1.0) / 0.6, 0.0, 1.0) * 1.5707963267948966;
    const double g = 1.06 * standard_gravity;
    f.accel = {g * std::sin(angle), 0.0, g * std::cos(angle)};
    frames.push_back(f);
  }
  const auto segments = find_segments(frames, {});
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_NEAR(segments[0].start_t, 1.0, 0.15);
  // It ends once the slow mean that stands for gravity has caught up: within two time constants
  // (0.57 s with the default thresholds) for a turn at 7 times the threshold's rate.
  EXPECT_GT(segments[0].end_t, 1.5);
  EXPECT_LT(segments[0].end_t, 1.6 + 2 * 0.573);
  // A turn slower than the gyroscope threshold (20 deg/s) is rest, as it would be with a gyro.
  for (auto& f : frames) {
    const double angle = std::clamp(f.t / 3.0, 0.0, 1.0) * 0.8;  // 15 deg/s
    f.accel = {standard_gravity * std::sin(angle), 0.0, standard_gravity * std::cos(angle)};
  }
  EXPECT_TRUE(find_segments(frames, {}).empty());
}
