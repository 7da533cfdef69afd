#include "ws/encode.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

// Inside a named namespace, so the using-directive and the helpers stay out of the other test
// files of a unity batch.
namespace encode_tests {

using namespace marionette::ws;
using nlohmann::json;

namespace {
const mar_bone bones[2] = {{"hips", -1, {0, 1, 0}}, {"head", 0, {0, 0.6, 0}}};
const mar_skeleton skeleton{2, bones};
}  // namespace

TEST(Encode, PoseFollowsTheWireContract) {
  const double rotations[2][4] = {{1, 0, 0, 0}, {0.7071, 0, 0.7071, 0}};  // w x y z inside
  mar_pose_frame f{};
  f.t = 12.345678901234;
  f.seq = 42;
  f.skeleton = &skeleton;
  f.root[1] = 0.95;
  f.bone_count = 2;
  f.rotations = rotations;
  pose_encoder enc;
  const json j = json::parse(enc.encode(f));
  EXPECT_EQ(j["type"], "pose");
  EXPECT_EQ(j["seq"], 42);
  EXPECT_EQ(j["t"].get<double>(), 12.345678901234);  // time survives exactly, for latency matching
  EXPECT_EQ(j["root"], json({0, 0.95, 0}));
  EXPECT_EQ(j["q"]["hips"], json({0, 0, 0, 1}));  // x y z w on the wire
  EXPECT_EQ(j["q"]["head"], json({0, 0.7071, 0, 0.7071}));
}

TEST(Encode, SkeletonListsBonesWithParentsAndRest) {
  const json j = json::parse(encode_skeleton(&skeleton, "default", default_topics));
  EXPECT_EQ(j["type"], "skeleton");
  EXPECT_EQ(j["pipeline"], "default");
  ASSERT_EQ(j["bones"].size(), 2u);
  EXPECT_EQ(j["bones"][1]["name"], "head");
  EXPECT_EQ(j["bones"][1]["parent"], 0);
  EXPECT_EQ(j["bones"][1]["rest"], json({0, 0.6, 0}));
  EXPECT_EQ(j["topics"], json({"pose", "gesture"}));
  EXPECT_EQ(json::parse(encode_skeleton(nullptr, "x", default_topics))["bones"], json::array());
}

TEST(Encode, GestureCarriesFeaturesAndUnknownsAsNull) {
  mar_gesture_candidate c[2] = {{"punch", 0.4, 0.9}, {"kick", 1.2, 1.0}};
  mar_gesture_event e{};
  e.t = 3.5;
  e.kind = MAR_GESTURE_RECOGNIZED;
  e.name = "punch \"fast\"";
  e.distance = 0.4;
  e.threshold = 0.9;
  e.start_t = 3.0;
  e.end_t = 3.5;
  e.speed = 1.5;
  e.duration = 0.5;
  e.amplitude = NAN;
  e.sub_segments = 2;
  e.candidate_count = 2;
  e.candidates = c;
  const json j = json::parse(encode_gesture(e));
  EXPECT_EQ(j["type"], "gesture");
  EXPECT_EQ(j["event"], "recognized");
  EXPECT_EQ(j["name"], "punch \"fast\"");
  EXPECT_EQ(j["distance"], 0.4);
  EXPECT_EQ(j["features"]["speed"], 1.5);
  EXPECT_TRUE(j["features"]["amplitude"].is_null());
  EXPECT_EQ(j["sub_segments"], 2);
  EXPECT_EQ(j["candidates"][1]["name"], "kick");
  EXPECT_FALSE(j.contains("progress"));

  e.kind = MAR_GESTURE_START;
  e.name = nullptr;
  const json s = json::parse(encode_gesture(e));
  EXPECT_EQ(s["event"], "start");
  EXPECT_TRUE(s["name"].is_null());
}

TEST(Encode, GestureMeasuresHaveSixDigitsAndTimesAreExact) {
  mar_gesture_candidate c{"punch", 0.1 + 0.2, 2.0 / 3.0};
  mar_gesture_event e{};
  e.kind = MAR_GESTURE_PARTIAL;
  e.t = 12.345678912345;
  e.start_t = 11.000000000001;
  e.end_t = e.t;
  e.distance = 1.0000000000000036;
  e.threshold = 2.0 / 3.0;
  e.progress = 1.0 / 3.0;
  e.speed = 1.0000000000000036;
  e.duration = 0.1 + 0.2;
  e.amplitude = 123456789.0;
  e.candidate_count = 1;
  e.candidates = &c;
  const std::string text = encode_gesture(e);
  EXPECT_NE(text.find(R"("distance":1,)"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("threshold":0.666667,)"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("progress":0.333333,)"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("speed":1,"duration":0.3,"amplitude":1.23457e+08)"), std::string::npos) << text;
  EXPECT_NE(text.find(R"({"name":"punch","distance":0.3,"threshold":0.666667})"), std::string::npos) << text;
  const json j = json::parse(text);
  EXPECT_EQ(j["t"].get<double>(), e.t);
  EXPECT_EQ(j["start_t"].get<double>(), e.start_t);
}

TEST(Encode, MotionAndImuAreValidJson) {
  mar_motion_sample m{};
  m.t = 1;
  m.q[0] = 1;
  m.flags = MAR_MOTION_REST;
  m.imu.mag[0] = NAN;
  const json mj = json::parse(encode_motion(m));
  EXPECT_EQ(mj["q"], json({0, 0, 0, 1}));
  EXPECT_EQ(mj["rest"], true);
  mar_imu_sample s{};
  s.mag[0] = s.mag[1] = s.mag[2] = NAN;
  s.temperature = NAN;
  const json ij = json::parse(encode_imu(s));
  EXPECT_TRUE(ij["mag"][0].is_null());
  EXPECT_TRUE(ij["temperature"].is_null());
}

TEST(Topics, ParseKnownNamesAndRefuseOthers) {
  unsigned t = 0;
  std::string error;
  ASSERT_TRUE(parse_topics("pose,motion", t, error));
  EXPECT_EQ(t, topic_bit(topic::pose) | topic_bit(topic::motion));
  EXPECT_EQ(topics_to_string(t), "pose,motion");
  ASSERT_TRUE(parse_topics("sensor,imu", t, error));
  EXPECT_EQ(topics_to_string(t), "imu,sensor");
  EXPECT_FALSE(parse_topics("pose,video", t, error));
  EXPECT_EQ(error, "unknown topic \"video\" (known: pose, gesture, motion, imu, sensor)");
  EXPECT_FALSE(parse_topics("", t, error));
  EXPECT_EQ(error, "no topic given");
}

TEST(Encode, PoseEncodingIsJsonOrBinary) {
  pose_encoding e = pose_encoding::json;
  std::string error;
  EXPECT_TRUE(parse_pose_encoding("binary", e, error));
  EXPECT_EQ(e, pose_encoding::binary);
  EXPECT_TRUE(parse_pose_encoding("json", e, error));
  EXPECT_EQ(e, pose_encoding::json);
  EXPECT_FALSE(parse_pose_encoding("msgpack", e, error));
  EXPECT_EQ(error, "unknown encoding \"msgpack\" (known: json, binary)");
  EXPECT_EQ(to_string(pose_encoding::binary), "binary");
}

}  // namespace encode_tests
