#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "gesture_csv.hpp"
#include "gesture_eval.hpp"

using namespace marionette::recognizer;

namespace {

nlohmann::json eval(gesture_eval_options o) {
  o.json = true;
  std::ostringstream out, err;
  EXPECT_EQ(run_gesture_eval(o, out, err), 0) << err.str();
  return nlohmann::json::parse(out.str());
}

const std::string data = std::string(MARIONETTE_SHARED_DIR) + "/data/gestures/";

// The issue's protocol on android-digits: within the user, the first 5 recordings of each digit
// to train, the other 25 to test.
gesture_eval_options android_digits_within_user() {
  gesture_eval_options o;
  o.csv = data + "android-digits/android_digits.csv";
  o.protocol = "within";
  o.group = {"user"};
  o.train = 5;
  return o;
}

}  // namespace

// The figures recorded in docs/recognizer.md, with a small tolerance.
TEST(RecognizerAccuracy, RacketSportsPlainDtwBaseline) {
  gesture_eval_options o;
  o.csv = data + "racketsports/racketsports.csv";
  o.templates = "all";
  o.closed_set = true;
  o.params_json =
      R"({"features": {"normalise": "none"}, "dtw": {"band": 0.1}, "segmentation": {"mode": "off"},
                      "training": {"recent_examples": 0}})";
  const auto j = eval(o);
  EXPECT_EQ(j["tested"], 152);
  EXPECT_NEAR(j["accuracy"].get<double>(), 0.8947, 0.005);
  EXPECT_EQ(j["confusion"].size(), 4u);
  EXPECT_EQ(j["confusion"]["Squash_ForehandBoast"]["null"], 0);
  EXPECT_FALSE(j.contains("adopted"));
  // With the default template adaptation: its test recordings are other players' than its
  // training ones, so there is no drift to follow, and adopting only unambiguous recognitions
  // costs nothing (adopting every accepted one cost 3.3 points).
  o.params_json =
      R"({"features": {"normalise": "none"}, "dtw": {"band": 0.1}, "segmentation": {"mode": "off"}})";
  const auto adapted = eval(o);
  EXPECT_EQ(adapted["adopted"], 97);
  EXPECT_NEAR(adapted["accuracy"].get<double>(), 0.8947, 0.005);
}

TEST(RecognizerAccuracy, AndroidDigitsWithinUser) {
  gesture_eval_options o = android_digits_within_user();
  o.closed_set = true;
  // The baseline: plain 1-NN DTW on z-normalised raw accel + gyro, whole recordings.
  o.params_json =
      R"({"features": {"normalise": "zscore"}, "dtw": {"band": 0.1}, "segmentation": {"mode": "off"},
                      "training": {"recent_examples": 0}})";
  const auto plain = eval(o);
  EXPECT_EQ(plain["tested"], 250);
  EXPECT_NEAR(plain["accuracy"].get<double>(), 0.824, 0.01);
  // The shipped defaults over the fusion stage's output: gravity-free acceleration, angular
  // rate and the hand's tilt against gravity, each stroke padded by 15 % of its length, at most
  // 0.3 s, one template per class and its five latest unambiguous recognitions (docs/recognizer.md).
  o.params_json = "{}";
  o.fusion = true;
  const auto fused = eval(o);
  EXPECT_EQ(fused["features"], nlohmann::json({"linear_accel_local", "gyro", "tilt"}));
  // 21 strokes fill their 5 s window, with less rest at both ends than a pause that would end a
  // gesture: kept whole, as a recording of one whole gesture would be.
  EXPECT_EQ(fused["segmented"], 279);
  EXPECT_EQ(fused["adopted"], 199);
  EXPECT_NEAR(fused["accuracy"].get<double>(), 0.960, 0.01);
  // Open set with the default threshold rule: genuine gestures kept and unknown ones rejected,
  // both above the issue's reference (mean + 3 sd: about 88 and 91 %).
  o.closed_set = false;
  o.open_set = true;
  const auto open = eval(o);
  EXPECT_NEAR(open["accuracy"].get<double>(), 0.900, 0.01);
  EXPECT_NEAR(open["unknown_rejected"].get<double>(), 0.944, 0.01);
  // Without fusion (the file's accel + gyro).
  o.fusion = false;
  o.closed_set = true;
  o.open_set = false;
  EXPECT_NEAR(eval(o)["accuracy"].get<double>(), 0.956, 0.01);
}

TEST(RecognizerAccuracy, AndroidDigitsWithThePapersEulerAnglesAndNoPadding) {
  // The earlier defaults, the paper's features as they are and no adaptation: 2 points lower closed
  // and open than the same without adaptation below.
  gesture_eval_options o = android_digits_within_user();
  o.fusion = true;
  o.closed_set = true;
  o.params_json =
      R"({"features": {"channels": ["linear_accel_local", "gyro", "euler"]}, "segmentation": {"padding": 0},
                      "training": {"recent_examples": 0}})";
  const auto fused = eval(o);
  EXPECT_EQ(fused["features"], nlohmann::json({"linear_accel_local", "gyro", "euler"}));
  EXPECT_NEAR(fused["accuracy"].get<double>(), 0.908, 0.01);
  o.closed_set = false;
  o.open_set = true;
  const auto open = eval(o);
  EXPECT_NEAR(open["accuracy"].get<double>(), 0.812, 0.01);
  EXPECT_NEAR(open["unknown_rejected"].get<double>(), 0.904, 0.01);
}

TEST(RecognizerAccuracy, AndroidDigitsWithoutTemplateAdaptation) {
  // The defaults with adaptation off: the paper's template alone. The later repetitions drift
  // from the first five, beyond their class's threshold (docs/recognizer.md), so fewer are kept.
  gesture_eval_options o = android_digits_within_user();
  o.fusion = true;
  o.closed_set = true;
  o.params_json = R"({"training": {"recent_examples": 0}})";
  const auto fused = eval(o);
  EXPECT_FALSE(fused.contains("adopted"));
  EXPECT_NEAR(fused["accuracy"].get<double>(), 0.928, 0.01);
  o.closed_set = false;
  o.open_set = true;
  const auto open = eval(o);
  EXPECT_NEAR(open["accuracy"].get<double>(), 0.832, 0.01);
  EXPECT_NEAR(open["unknown_rejected"].get<double>(), 0.928, 0.01);
}

TEST(RecognizerAccuracy, StrokesCutFromTheirWindowsAreWholeGesturesAlsoWithAnAccelerometerAlone) {
  // The digits cut at their strokes (the thresholds on the fused motion, no padding) and written
  // with their raw channels: a file of whole gestures, as a button or an editor makes them.
  const auto strokes = (std::filesystem::temp_directory_path() / "marionette-strokes.csv").string();
  gesture_eval_options cut = android_digits_within_user();
  cut.fusion = true;
  cut.cut_csv = strokes;
  cut.params_json = R"({"segmentation": {"padding": 0}})";
  eval(cut);
  gesture_eval_options o = android_digits_within_user();
  o.csv = strokes;
  o.closed_set = true;
  const auto detected = eval(o);
  EXPECT_EQ(detected["segmented"], 0);  // the detection agrees with --presegmented
  EXPECT_EQ(detected["features"], nlohmann::json({"accel", "gyro"}));
  o.presegmented = true;
  EXPECT_EQ(eval(o)["accuracy"], detected["accuracy"]);
  EXPECT_NEAR(detected["accuracy"].get<double>(), 0.884, 0.01);

  // The same strokes with the accelerometer alone. ||a| - g| does not see a turn, and cut most of
  // the strokes down to their pushes (56.8 %); the accelerometer's distance from its slow mean
  // sees both (docs/recognizer.md, "Generality").
  auto file = read_labelled_csv(strokes);
  file.has_gyro = file.has_mag = false;
  const auto accel = (std::filesystem::temp_directory_path() / "marionette-strokes-accel.csv").string();
  {
    std::ofstream out(accel);
    write_labelled_csv(out, file);
  }
  o.csv = accel;
  o.presegmented = false;
  const auto alone = eval(o);
  EXPECT_EQ(alone["features"], nlohmann::json({"accel"}));
  EXPECT_NEAR(alone["accuracy"].get<double>(), 0.924, 0.01);
  std::filesystem::remove(strokes);
  std::filesystem::remove(accel);
}

TEST(RecognizerAccuracy, DetailsSayWhyEachRecordingWentWhereItWent) {
  gesture_eval_options o;
  o.csv = data + "racketsports/racketsports.csv";
  o.templates = "all";
  o.open_set = true;
  o.details = true;
  const auto j = eval(o);
  ASSERT_EQ(j["recordings"].size(), j["tested"].get<std::size_t>());
  long right = 0, rejected = 0, unknown_rejected = 0;
  for (const auto& r : j["recordings"]) {
    ASSERT_FALSE(r["nearest"].empty());
    const auto& first = r["nearest"][0];
    // The verdict follows from the nearest class, its distance and its threshold.
    if (first["distance"].get<double>() <= first["threshold"].get<double>())
      EXPECT_EQ(r["predicted"], first["class"]);
    else
      EXPECT_TRUE(r["predicted"].is_null());
    for (std::size_t k = 1; k < r["nearest"].size(); ++k)
      EXPECT_LE(r["nearest"][k - 1]["distance"].get<double>(), r["nearest"][k]["distance"].get<double>());
    right += r["predicted"] == r["gesture"];
    rejected += r["predicted"].is_null();
    unknown_rejected += r["without_its_class"].is_null();
    EXPECT_GT(r["duration"].get<double>(), 0.0);
  }
  EXPECT_EQ(right, std::lround(j["accuracy"].get<double>() * j["tested"].get<double>()));
  EXPECT_EQ(rejected, j["rejected"]);
  EXPECT_EQ(unknown_rejected, std::lround(j["unknown_rejected"].get<double>() * j["tested"].get<double>()));
}

TEST(RecognizerAccuracy, BadInputIsExitTwoWithAReason) {
  gesture_eval_options o;
  o.csv = data + "racketsports/racketsports.csv";
  o.protocol = "sideways";
  std::ostringstream out, err;
  EXPECT_EQ(run_gesture_eval(o, out, err), 2);
  EXPECT_EQ(err.str(),
            "gesture-eval: --protocol: unknown protocol \"sideways\" (use split, within or leave-one-out)\n");
  o.protocol = "split";
  o.templates = "zero";
  err.str("");
  EXPECT_EQ(run_gesture_eval(o, out, err), 2);
  EXPECT_EQ(err.str(), "gesture-eval: --templates must be a positive count or \"all\"\n");
  o.templates = "1";
  o.csv = "/nonexistent.csv";
  err.str("");
  EXPECT_EQ(run_gesture_eval(o, out, err), 2);
  EXPECT_EQ(err.str(), "gesture-eval: cannot open /nonexistent.csv\n");
  // A cut that cannot be written (its folder would be inside a file) is refused by name.
  o.csv = data + "racketsports/racketsports.csv";
  const std::string blocked = o.csv + "/cut.csv";
  o.cut_csv = blocked;
  err.str("");
  EXPECT_EQ(run_gesture_eval(o, out, err), 2);
  EXPECT_EQ(err.str(), "gesture-eval: --cut: cannot write " + blocked + "\n");
}
