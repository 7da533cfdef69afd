#include "synth_eval.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "shared_clips.hpp"

namespace marionette::synthesizer {
namespace {

TEST(SynthesizerEval, PrintsTheMetricsAsJson) {
  synth_eval_options o;
  o.clip = testing::bandai("kick_normal_001");
  o.style = testing::bandai("walk_angry_001");
  o.alpha = 0.5;
  o.json = true;
  std::ostringstream out, err;
  ASSERT_EQ(run_synth_eval(o, out, err), 0) << err.str();
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_LT(j["reconstruction_max_deg"].get<double>(), 1e-6);
  EXPECT_EQ(j["joint_limit_violations"], 0);
  EXPECT_LT(j["bone_length_change"].get<double>(), 1e-12);
  EXPECT_LE(j["jerk_ratio"].get<double>(), 1.5);
  EXPECT_LE(j["foot_sliding_ratio"].get<double>(), 1.0 + 1e-9);
  EXPECT_GT(j["fit_ms"].get<double>(), 0.0);
  EXPECT_GT(j["frame_us"].get<double>(), 0.0);
}

TEST(SynthesizerEval, GestureRecordingAndMirroredDefault) {
  synth_eval_options o;
  o.clip = testing::bandai("punch_normal_001");
  o.gesture = std::string(MARIONETTE_SHARED_DIR) + "/data/gestures/android-digits/android_digits.csv";
  o.joints = "rightArm";
  o.json = true;
  std::ostringstream out, err;
  ASSERT_EQ(run_synth_eval(o, out, err), 0) << err.str();
  EXPECT_LT(nlohmann::json::parse(out.str())["reconstruction_max_deg"].get<double>(), 1e-6);
  synth_eval_options m;
  m.clip = testing::cmu("02_01");
  m.mapping_json = R"({"joints": ["leftLeg"], "alpha": 0.25})";
  std::ostringstream out2, err2;
  ASSERT_EQ(run_synth_eval(m, out2, err2), 0) << err2.str();
  EXPECT_NE(out2.str().find("foot_sliding_ratio"), std::string::npos);
}

TEST(SynthesizerEval, BadInputIsExitTwoWithAMessage) {
  std::ostringstream out, err;
  synth_eval_options o;
  EXPECT_EQ(run_synth_eval(o, out, err), 2);
  EXPECT_EQ(err.str(), "synth-eval: --clip is required\n");
  o.clip = testing::bandai("kick_normal_001");
  o.joints = "tail";
  std::ostringstream err2;
  EXPECT_EQ(run_synth_eval(o, out, err2), 2);
  EXPECT_EQ(err2.str(), "synth-eval: unknown joint or group 'tail'\n");
  o.joints = "";
  o.clip = "/nonexistent.bvh";
  std::ostringstream err3;
  EXPECT_EQ(run_synth_eval(o, out, err3), 2);
  EXPECT_EQ(err3.str(), "synth-eval: cannot open /nonexistent.bvh\n");
}

}  // namespace
}  // namespace marionette::synthesizer
