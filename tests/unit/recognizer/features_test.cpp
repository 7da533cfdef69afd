#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "classifier.hpp"
#include "features.hpp"
#include "gesture_csv.hpp"
#include "recording_fusion.hpp"
#include "recording_preparation.hpp"
#include "relative_rotation.hpp"
#include "training.hpp"

using namespace marionette::recognizer;

namespace {

// A stroke of gravity-free acceleration along `heading` (rad from east) in the horizontal plane,
// with the sensor's yaw equal to that heading: the same hand motion, the user facing elsewhere.
std::vector<motion_frame> stroke_facing(double heading) {
  std::vector<motion_frame> out;
  for (int i = 0; i < 50; ++i) {
    motion_frame f;
    f.t = 0.02 * i;
    const double a = std::sin(std::numbers::pi * i / 49.0);
    const double forward = 2.0 * a, left = 0.5 * a * a, up = 0.3 * a;
    f.linear_accel = {forward * std::cos(heading) - left * std::sin(heading),
                      forward * std::sin(heading) + left * std::cos(heading), up};
    f.gyro = {0.1 * a, 0.2 * a, 0.3 * a};
    f.euler = {0.05 * a, 0.02 * a, wrap_angle(heading + 0.4 * a)};
    out.push_back(f);
  }
  return out;
}

series features_of(const std::vector<motion_frame>& frames, const std::string& normalise) {
  feature_settings s;
  s.normalise = normalise;
  return extract_gesture(frames, s).features;
}

gesture_example example(const std::string& id, std::vector<double> values) {
  gesture_example e;
  e.id = id;
  e.sample.features = series(1);
  for (std::size_t i = 0; i < values.size(); ++i)
    e.sample.features.push_back(std::span<const double>(&values[i], 1), 0.01 * static_cast<double>(i));
  return e;
}

gesture_class one_template_class(const std::string& name, std::vector<double> values, double threshold) {
  gesture_class c;
  c.name = name;
  c.examples.push_back(example(name, std::move(values)));
  c.templates = {0};
  c.threshold = threshold;
  return c;
}

}  // namespace

TEST(RecognizerFeatures, DefaultsAreHeadingFreeAccelerationGyroAndTiltPooledPerGroup) {
  const feature_settings s;
  ASSERT_EQ(s.channels.size(), 3u);
  EXPECT_EQ(s.channels[0].name, "linear_accel_local");
  EXPECT_EQ(s.channels[1].name, "gyro");
  EXPECT_EQ(s.channels[2].name, "tilt");
  EXPECT_EQ(s.normalise, "group");
}

TEST(RecognizerFeatures, TiltAndRotationSinceTheStartAreWhatTheHandDid) {
  constexpr double pi = std::numbers::pi;
  // Held upright (rolled 90 degrees, like the android-digits phone): up is the sensor's +y,
  // whatever the heading.
  for (double yaw : {0.0, 0.7, -2.5}) {
    const vec3 up = up_in_sensor(quat_from_euler({pi / 2, 0.0, yaw}));
    EXPECT_NEAR(up[0], 0.0, 1e-12);
    EXPECT_NEAR(up[1], 1.0, 1e-12);
    EXPECT_NEAR(up[2], 0.0, 1e-12);
  }
  // Turning 0.5 rad about the vertical from there is 0.5 rad about the start's sensor y axis.
  const vec3 r = rotation_since(quat_from_euler({pi / 2, 0.0, 0.3}), quat_from_euler({pi / 2, 0.0, 0.8}));
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  EXPECT_NEAR(r[1], 0.5, 1e-12);
  EXPECT_NEAR(r[2], 0.0, 1e-12);
  // The quaternion of the angles gives the angles back (the fusion stage's ZYX convention).
  const auto q = quat_from_euler({0.2, -0.4, 2.0});
  EXPECT_NEAR(std::atan2(2.0 * (q[0] * q[1] + q[2] * q[3]), 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2])), 0.2,
              1e-12);
  EXPECT_NEAR(std::asin(2.0 * (q[0] * q[2] - q[3] * q[1])), -0.4, 1e-12);
  EXPECT_NEAR(std::atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), 1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3])), 2.0,
              1e-12);
}

TEST(RecognizerFeatures, TiltAndRotationDoNotDependOnTheHeading) {
  for (const char* name : {"tilt", "rotation"}) {
    feature_settings s;
    s.channels = {{name, 1.0}};
    const auto a = extract_gesture(stroke_facing(0.3), s).features;
    const auto b = extract_gesture(stroke_facing(2.9), s).features;  // across +-pi from the first
    ASSERT_EQ(a.values.size(), b.values.size());
    for (std::size_t i = 0; i < a.values.size(); ++i)
      EXPECT_NEAR(a.values[i], b.values[i], 1e-9) << name << i;
  }
}

TEST(RecognizerFeatures, LocalAccelerationDoesNotDependOnTheHeading) {
  const series a = features_of(stroke_facing(0.3), "group");
  const series b = features_of(stroke_facing(2.9), "group");  // across +-pi from the first
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) EXPECT_NEAR(a.values[i], b.values[i], 1e-9) << i;
  // The earth-frame channel does depend on it.
  feature_settings earth;
  earth.channels = {{"linear_accel", 1.0}};
  const auto ea = extract_gesture(stroke_facing(0.3), earth).features;
  const auto eb = extract_gesture(stroke_facing(2.9), earth).features;
  EXPECT_GT(dtw_distance(ea, eb).distance, 0.5);
}

TEST(RecognizerFeatures, GroupNormalisationKeepsTheDirectionOfAVector) {
  // One spread for the three axes: a stroke mostly along x stays mostly along x.
  feature_settings s;
  s.channels = {{"linear_accel_local", 1.0}};
  s.normalise = "group";
  const auto g = extract_gesture(stroke_facing(0.0), s);
  ASSERT_EQ(g.scale.size(), 3u);
  EXPECT_DOUBLE_EQ(g.scale[0], g.scale[1]);
  EXPECT_DOUBLE_EQ(g.scale[0], g.scale[2]);
  s.normalise = "zscore";
  const auto z = extract_gesture(stroke_facing(0.0), s);
  EXPECT_GT(z.scale[2], 3.0 * z.scale[0]);  // per axis, the small vertical part is blown up
}

TEST(RecognizerFeatures, SmoothingIsACentredMovingAverageInSeconds) {
  series s(1);
  for (int i = 0; i < 5; ++i) {
    const double v = i == 2 ? 3.0 : 0.0;
    s.push_back(std::span<const double>(&v, 1), 0.1 * i);
  }
  smooth_features(s, 0.25);  // rows within +-0.125 s: the row and its two neighbours
  EXPECT_DOUBLE_EQ(s.values[0], 0.0);
  EXPECT_DOUBLE_EQ(s.values[1], 1.0);
  EXPECT_DOUBLE_EQ(s.values[2], 1.0);
  EXPECT_DOUBLE_EQ(s.values[3], 1.0);
  EXPECT_DOUBLE_EQ(s.values[4], 0.0);
}

TEST(RecognizerClassifier, ClosedSetNearestWinsEvenWhenEveryLengthIsRefused) {
  // Templates of 10 rows; the query has 30: the length guard (ratio 2) refuses every pair.
  std::vector<gesture_class> classes{one_template_class("low", std::vector<double>(10, 0.0), 0.1),
                                     one_template_class("high", std::vector<double>(10, 5.0), 0.1)};
  const series query = example("q", std::vector<double>(30, 1.0)).sample.features;
  classifier_settings s;
  s.null_class = false;
  const classification closed = classify(classes, query, s);
  ASSERT_TRUE(closed.accepted);
  ASSERT_FALSE(closed.candidates.empty());
  EXPECT_EQ(classes[closed.candidates.front().class_index].name, "low");
  EXPECT_NEAR(closed.candidates.front().distance, 1.0, 1e-12);
  // With the null class on, the guard still rejects.
  s.null_class = true;
  const classification open = classify(classes, query, s);
  EXPECT_FALSE(open.accepted);
  EXPECT_TRUE(open.candidates.empty());
}

TEST(RecognizerClassifier, RatioTestRejectsAGestureAsNearTwoClasses) {
  std::vector<gesture_class> classes{one_template_class("a", std::vector<double>(10, 0.0), 10.0),
                                     one_template_class("b", std::vector<double>(10, 2.0), 10.0)};
  classifier_settings s;
  s.max_ratio = 0.8;
  s.candidates = 1;  // the test still looks at the second class
  // 0.2 from a, 1.8 from b: ratio 0.11, accepted.
  const auto clear = classify(classes, example("q", std::vector<double>(10, 0.2)).sample.features, s);
  EXPECT_TRUE(clear.accepted);
  EXPECT_EQ(clear.candidates.size(), 2u);
  // 0.9 from a, 1.1 from b: ratio 0.82, rejected although within a's threshold.
  const auto between = classify(classes, example("q", std::vector<double>(10, 0.9)).sample.features, s);
  EXPECT_FALSE(between.accepted);
  EXPECT_EQ(classes[between.candidates.front().class_index].name, "a");
  s.max_ratio = 1.0;  // off
  EXPECT_TRUE(classify(classes, example("q", std::vector<double>(10, 0.9)).sample.features, s).accepted);
}

TEST(RecognizerTraining, MeanRuleScalesTheMeanDistance) {
  training_settings s;
  s.threshold_rule = "mean";
  s.scale = 1.5;
  EXPECT_DOUBLE_EQ(threshold_from_distances({1.0, 2.0, 3.0}, s), 3.0);
}

TEST(RecognizerFusion, RecordedDigitGetsGravityFreeAccelerationAndOrientation) {
  const auto file = read_labelled_csv(std::string(MARIONETTE_SHARED_DIR) +
                                      "/data/gestures/android-digits/android_digits.csv");
  ASSERT_TRUE(file.has_accel && file.has_gyro && file.has_mag);
  const auto& raw = file.recordings.front().frames;
  const auto fused = fuse_recording(raw);
  ASSERT_EQ(fused.size(), raw.size());
  // Hand-held from the first sample: gravity is removed from there on (what is left is the hand's
  // tremor and the phone's accelerometer scale error, well under the 0.2 g segmentation
  // threshold), and the orientation is known at once.
  for (std::size_t i = 0; i < 10; ++i) {
    ASSERT_TRUE(known(fused[i].linear_accel) && known(fused[i].euler) && known(fused[i].linear_accel_body));
    EXPECT_LT(norm(fused[i].linear_accel), 0.15 * standard_gravity) << i;
    EXPECT_DOUBLE_EQ(fused[i].t, raw[i].t);
  }
  // Held upright (the phone's y axis up, az near 0): roll near 90 degrees.
  EXPECT_NEAR(std::fabs(fused[0].euler[0]), std::numbers::pi / 2, 0.35);
  // Frames without a gyro are left as they are.
  std::vector<motion_frame> accel_only = raw;
  for (auto& f : accel_only) f.gyro = nan3;
  const auto same = fuse_recording(accel_only);
  EXPECT_FALSE(known(same.front().linear_accel));
}
