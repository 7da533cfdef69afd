// sink.recorder and its formats: NDJSON reads back exactly, the BVH export read back by the
// project's own BVH loader gives the recorded rotations and root positions, the stage saves
// what it recorded, atomically, when it stops, and a recording holds the chosen streams (samples,
// motion, gestures, poses) in the order they came.
#include "sinks/pose_bvh.hpp"
#include "sinks/pose_recording.hpp"
#include "sinks/recorder_sink.hpp"
#include "sinks_test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bvh.hpp>
#include <cmath>
#include <fstream>
#include <sstream>

// A named namespace: these helpers stay out of the other files of a unity batch.
namespace recorder_tests {

using namespace marionette::sinks;
using marionette::sinks::testing::small_skeleton;
using marionette::sinks::testing::stage_handle;
using marionette::sinks::testing::test_host;
using marionette::sinks::testing::test_pose;
namespace synth = marionette::synthesizer;

// Frames at exactly 1/60 s, each bone turning about its own axis a bit more every frame, with
// angles up to about 170 degrees so the Euler conversion meets large rotations too.
pose_recording moving_recording(int frames) {
  pose_recording rec;
  rec.set_skeleton(small_skeleton());
  for (int f = 0; f < frames; ++f) {
    recorded_frame fr;
    fr.seq = 100 + f;
    fr.t = 2.0 + f / 60.0;
    fr.root = {0.01 * f, 0.95 + 0.001 * f, -0.02 * f};
    for (size_t b = 0; b < rec.bones.size(); ++b) {
      const double angle = 0.05 * (f + 1) * (b + 1) * (f % 2 ? 1 : -1) * 0.5;
      synth::vec3 axis(std::sin(b + 1.0), std::cos(2.0 * b), 0.3 * b - 0.5);
      const synth::quat q(Eigen::AngleAxisd(std::clamp(angle, -2.95, 2.95), axis.normalized()));
      fr.rotations.push_back({q.w(), q.x(), q.y(), q.z()});
    }
    rec.frames.push_back(fr);
  }
  return rec;
}

double angle_between(const synth::quat& a, const synth::quat& b) {
  return 2.0 * std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

TEST(PoseRecording, NdjsonReadsBackExactly) {
  const pose_recording rec = moving_recording(12);
  const pose_recording back = parse_ndjson(to_ndjson(rec));
  ASSERT_EQ(back.bones.size(), rec.bones.size());
  for (size_t b = 0; b < rec.bones.size(); ++b) {
    EXPECT_EQ(back.bones[b].name, rec.bones[b].name);
    EXPECT_EQ(back.bones[b].parent, rec.bones[b].parent);
    EXPECT_EQ(back.bones[b].rest, rec.bones[b].rest);
  }
  ASSERT_EQ(back.frames.size(), rec.frames.size());
  for (size_t f = 0; f < rec.frames.size(); ++f) {
    EXPECT_EQ(back.frames[f].seq, rec.frames[f].seq);
    EXPECT_EQ(back.frames[f].t, rec.frames[f].t);
    EXPECT_EQ(back.frames[f].root, rec.frames[f].root);
    EXPECT_EQ(back.frames[f].rotations, rec.frames[f].rotations);
  }
}

TEST(PoseRecording, ParseErrorsNameTheLine) {
  try {
    parse_ndjson("{\"type\":\"pose\",\"t\":1}\n");
    FAIL() << "no error";
  } catch (const recording_error& e) {
    EXPECT_EQ(e.line(), 1);
    EXPECT_STREQ(e.what(), "line 1: a pose before the skeleton");
  }
  const std::string skeleton = to_ndjson(moving_recording(0));
  try {
    parse_ndjson(skeleton + "{\"type\":\"pose\",\"t\":1,\"root\":[0,0],\"q\":{}}\n");
    FAIL() << "no error";
  } catch (const recording_error& e) {
    EXPECT_STREQ(e.what(), "line 2: root: expected [x, y, z]");
  }
}

TEST(PoseBvh, ExportReadBackByTheBvhLoaderGivesTheSameRotations) {
  const pose_recording rec = moving_recording(40);
  bvh_export_settings settings;
  settings.fps = 60.0;  // the recording's own rate: every BVH frame lands on a recorded frame
  settings.bone_names = {{"hips", "Hips"}, {"leftUpperArm", "LeftArm"}};
  const synth::bvh_motion m = synth::parse_bvh(to_bvh_text(rec, settings));
  ASSERT_EQ(m.joints.size(), rec.bones.size());
  EXPECT_EQ(m.joints[0].name, "Hips");
  EXPECT_EQ(m.find("LeftArm"), 4);
  EXPECT_EQ(m.find("spine"), 1);
  ASSERT_EQ(m.frame_count, 40);
  EXPECT_NEAR(m.frame_time, 1.0 / 60.0, 1e-9);
  double worst = 0;
  for (int f = 0; f < m.frame_count; ++f) {
    for (size_t b = 0; b < rec.bones.size(); ++b) {
      const auto& r = rec.frames[f].rotations[b];
      const synth::quat recorded(r[0], r[1], r[2], r[3]);
      worst = std::max(worst, angle_between(synth::bvh_local_rotation(m, static_cast<int>(b), f), recorded));
    }
    const synth::vec3 root = synth::bvh_local_translation(m, 0, f);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(root[k], rec.frames[f].root[k], 1e-9);
  }
  EXPECT_LT(worst, 1e-6) << "radians";
  // Offsets are the rest offsets, in metres.
  EXPECT_NEAR(m.joints[3].offset.z(), 0.02, 1e-12);
}

TEST(PoseBvh, ResamplesAnIrregularRecordingAtTheGivenRate) {
  pose_recording rec = moving_recording(3);
  rec.frames[1].t = 2.05;  // recorded at 2.0, 2.05 and 2.1: every 50 ms
  rec.frames[2].t = 2.1;
  bvh_export_settings settings;
  settings.fps = 20.0;
  const synth::bvh_motion m = synth::parse_bvh(to_bvh_text(rec, settings));
  ASSERT_EQ(m.frame_count, 3);  // 2.0, 2.05, 2.1
  const auto& r = rec.frames[1].rotations[2];
  EXPECT_LT(angle_between(synth::bvh_local_rotation(m, 2, 1), synth::quat(r[0], r[1], r[2], r[3])), 1e-6);
}

TEST(RecorderSink, SavesWhatItRecordedWhenItStops) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("marionette-recorder-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  test_host host;
  {
    stage_handle stage(host, "sink.recorder",
                       {{"dir", dir.string()}, {"record", "take1"}, {"max_frames", 3}});
    ASSERT_TRUE(stage.created()) << stage.error().message;
    ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
    for (int i = 0; i < 5; ++i) {
      const test_pose pose(i, 0.1 * i);
      ASSERT_EQ(stage.process(pose.frame), MAR_OK);
    }
    EXPECT_EQ(host.counter("recorded"), 3u);
    EXPECT_EQ(host.counter("dropped", "max_frames"), 2u);
    EXPECT_EQ(host.gauge("recording"), 1.0);
  }
  EXPECT_EQ(host.gauge("recording"), 0.0);
  std::ifstream in(dir / "take1.ndjson");
  std::stringstream text;
  text << in.rdbuf();
  const pose_recording rec = parse_ndjson(text.str());
  ASSERT_EQ(rec.frames.size(), 3u);
  EXPECT_EQ(rec.bones.size(), small_skeleton().bone_count);
  const test_pose expected(2, 0.2);
  EXPECT_EQ(rec.frames[2].seq, 2u);
  EXPECT_EQ(rec.frames[2].rotations[3][1], expected.rotations[3][1]);
  // Nothing but the file itself: the temporary of the atomic write is gone.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()),
            1);
  std::filesystem::remove_all(dir);
}

TEST(PoseRecording, OtherLinesKeepTheirPlaceAmongThePoses) {
  pose_recording rec = moving_recording(2);
  rec.lines = {{0, R"({"type":"imu","t":2})"},
               {1, R"({"type":"gesture","event":"start","t":2.01})"},
               {2, R"({"type":"imu","t":2.02})"}};
  const std::string text = to_ndjson(rec);
  const auto types_of = [](const std::string& ndjson) {
    std::vector<std::string> types;
    std::istringstream in(ndjson);
    for (std::string line; std::getline(in, line);) types.push_back(nlohmann::json::parse(line)["type"]);
    return types;
  };
  EXPECT_EQ(types_of(text), (std::vector<std::string>{"skeleton", "imu", "pose", "gesture", "pose", "imu"}));
  const pose_recording back = parse_ndjson(text);
  ASSERT_EQ(back.lines.size(), 3u);
  EXPECT_EQ(back.lines[1].before_frame, 1u);
  EXPECT_EQ(back.lines[2].text, rec.lines[2].text);
  EXPECT_EQ(types_of(to_ndjson(back)), types_of(text));
  // Gestures alone: no skeleton line, and read back only when a skeleton is not required.
  pose_recording gestures;
  gestures.lines = {{0, R"({"type":"gesture","event":"end","t":1})"}};
  EXPECT_EQ(to_ndjson(gestures), "{\"type\":\"gesture\",\"event\":\"end\",\"t\":1}\n");
  EXPECT_THROW(parse_ndjson(to_ndjson(gestures)), recording_error);
  EXPECT_EQ(parse_ndjson(to_ndjson(gestures), false).lines.size(), 1u);
}

TEST(RecorderSink, RecordsTheChosenStreamsInArrivalOrder) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("marionette-recorder-topics-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  test_host host;
  mar_imu_sample imu{};
  imu.t = 0.1;
  imu.seq = 7;
  imu.gyro[0] = 0.1 + 1e-12;  // full precision survives
  imu.accel[2] = 9.81;
  imu.mag[0] = imu.mag[1] = imu.mag[2] = std::nan("");
  imu.temperature = std::nan("");
  imu.buttons = 1;
  mar_motion_sample motion{};
  motion.t = 0.1;
  motion.q[0] = 1.0;
  motion.imu = imu;
  motion.flags = MAR_MOTION_REST;
  mar_gesture_event gesture{};
  gesture.t = 0.2;
  gesture.kind = MAR_GESTURE_RECOGNIZED;
  gesture.name = "punch";
  gesture.distance = 0.25;
  const auto message = [](mar_message_type type, const void* data) {
    mar_message m{};
    m.type = type;
    m.as.any = data;
    return m;
  };
  {
    stage_handle stage(
        host, "sink.recorder",
        {{"dir", dir.string()}, {"record", "all"}, {"topics", {"imu", "motion", "gesture", "pose"}}});
    ASSERT_TRUE(stage.created()) << stage.error().message;
    ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
    ASSERT_EQ(stage.process(message(MAR_MSG_IMU, &imu)), MAR_OK);
    ASSERT_EQ(stage.process(message(MAR_MSG_MOTION, &motion)), MAR_OK);
    const test_pose pose(1, 0.1);
    ASSERT_EQ(stage.process(pose.frame), MAR_OK);
    ASSERT_EQ(stage.process(gesture), MAR_OK);
    EXPECT_EQ(host.counter("recorded"), 4u);
  }
  std::ifstream in(dir / "all.ndjson");
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_EQ(lines[0]["type"], "skeleton");
  EXPECT_EQ(lines[1]["type"], "imu");
  EXPECT_EQ(lines[1]["seq"], 7);
  EXPECT_EQ(lines[1]["gyro"][0].get<double>(), 0.1 + 1e-12);
  EXPECT_TRUE(lines[1]["mag"][0].is_null());
  EXPECT_EQ(lines[1]["buttons"], 1);
  EXPECT_EQ(lines[2]["type"], "motion");
  EXPECT_EQ(lines[2]["q"], nlohmann::json({0.0, 0.0, 0.0, 1.0}));
  EXPECT_EQ(lines[2]["rest"], true);
  EXPECT_EQ(lines[3]["type"], "pose");
  EXPECT_EQ(lines[4]["type"], "gesture");
  EXPECT_EQ(lines[4]["event"], "recognized");
  EXPECT_EQ(lines[4]["name"], "punch");
  std::filesystem::remove_all(dir);
}

TEST(RecorderSink, RecordsOnlyPosesByDefaultAndRefusesAnUnknownTopic) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("marionette-recorder-default-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  test_host host;
  {
    stage_handle stage(host, "sink.recorder", {{"dir", dir.string()}, {"record", "poses"}});
    ASSERT_TRUE(stage.created()) << stage.error().message;
    ASSERT_EQ(stage.start(), MAR_OK);
    mar_imu_sample imu{};
    mar_message m{};
    m.type = MAR_MSG_IMU;
    m.as.imu = &imu;
    ASSERT_EQ(stage.process(m), MAR_OK);
    ASSERT_EQ(stage.process(test_pose(1, 0.1).frame), MAR_OK);
  }
  std::ifstream in(dir / "poses.ndjson");
  std::stringstream text;
  text << in.rdbuf();
  const pose_recording rec = parse_ndjson(text.str());
  EXPECT_EQ(rec.frames.size(), 1u);
  EXPECT_TRUE(rec.lines.empty());
  std::filesystem::remove_all(dir);

  stage_handle bad(host, "sink.recorder", {{"dir", "/tmp"}, {"topics", {"pose", "audio"}}});
  EXPECT_FALSE(bad.created());
  EXPECT_STREQ(bad.error().message, "topics: unknown topic \"audio\" (known: pose, gesture, motion, imu)");
}

TEST(RecorderSink, RefusesABadNameAtStart) {
  test_host host;
  stage_handle stage(host, "sink.recorder", {{"dir", "/tmp"}, {"record", "../escape"}});
  EXPECT_FALSE(stage.created());
  EXPECT_STREQ(stage.error().message, "record: a name is 1 to 64 letters, digits, '_' or '-'");
}

}  // namespace recorder_tests
