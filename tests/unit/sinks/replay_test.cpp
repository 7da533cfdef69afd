// sensor.pose_replay: a pose recording played back emits the recorded frames, in order, with
// their seq, t, root and rotations unchanged, on the recording's own skeleton, never earlier than
// the recorded timing divided by the rate; and a file that is not a pose recording is refused.
#include "sinks/pose_recording.hpp"
#include "sinks/pose_replay_source.hpp"
#include "sinks_test_support.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

// A named namespace: these helpers stay out of the other files of a unity batch.
namespace pose_replay_tests {

using namespace marionette::sinks;
using marionette::sinks::testing::small_skeleton;
using marionette::sinks::testing::stage_handle;
using marionette::sinks::testing::test_host;
namespace fs = std::filesystem;

// 20 frames 20 ms apart, every bone turned by its own angle per frame.
pose_recording turning_recording() {
  pose_recording rec;
  rec.set_skeleton(small_skeleton());
  for (int f = 0; f < 20; ++f) {
    recorded_frame fr;
    fr.seq = 500 + f;
    fr.t = 3.0 + 0.02 * f;
    fr.root = {0.001 * f, 0.9, -0.003 * f};
    for (size_t b = 0; b < rec.bones.size(); ++b) {
      const double half = 0.01 * (f + 1) * (b + 1);
      fr.rotations.push_back({std::cos(half), std::sin(half), 0.0, 0.0});
    }
    rec.frames.push_back(fr);
  }
  return rec;
}

class PoseReplay : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("marionette-pose-replay-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return (dir_ / name).string();
  }
  fs::path dir_;
};

TEST_F(PoseReplay, EmitsTheRecordedFramesAtTheirTimingOverTheRate) {
  const pose_recording rec = turning_recording();
  const std::string file = write("take.ndjson", to_ndjson(rec));
  test_host host;
  stage_handle stage(host, "sensor.pose_replay", {{"file", file}, {"rate", 2.0}});
  ASSERT_TRUE(stage.created()) << stage.error().message;
  const mar_skeleton& skeleton = stage.object<pose_replay_source>().skeleton();
  ASSERT_EQ(skeleton.bone_count, small_skeleton().bone_count);
  EXPECT_STREQ(skeleton.bones[4].name, small_skeleton().bones[4].name);
  EXPECT_EQ(skeleton.bones[4].parent, small_skeleton().bones[4].parent);
  // The replay's clock starts inside start(): no frame may leave before started + offset / rate.
  const double started = host.raw()->now(host.raw());
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return host.counter("passes") == 1; }));
  EXPECT_EQ(host.gauge("playing"), 0.0);
  const auto poses = host.poses();
  ASSERT_EQ(poses.size(), rec.frames.size());
  EXPECT_EQ(host.counter("replayed"), rec.frames.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].seq, rec.frames[i].seq);
    EXPECT_EQ(poses[i].t, rec.frames[i].t);
    EXPECT_EQ(poses[i].root, rec.frames[i].root);
    EXPECT_EQ(poses[i].rotations, rec.frames[i].rotations) << "frame " << i;
    EXPECT_EQ(poses[i].skeleton, &skeleton);
    // Never early (late is the machine's business): 20 ms apart at rate 2 is 10 ms apart.
    EXPECT_GE(poses[i].emitted_at - started, (rec.frames[i].t - rec.frames[0].t) / 2.0) << "frame " << i;
  }
}

TEST_F(PoseReplay, LoopsWhenAsked) {
  const std::string file = write("take.ndjson", to_ndjson(turning_recording()));
  test_host host;
  stage_handle stage(host, "sensor.pose_replay", {{"file", file}, {"rate", 20.0}, {"loop", true}});
  ASSERT_TRUE(stage.created()) << stage.error().message;
  ASSERT_EQ(stage.start(), MAR_OK);
  ASSERT_TRUE(host.wait_for([&] { return host.counter("passes") >= 2; }));
  stage.stop();
  const auto poses = host.poses();
  ASSERT_GE(poses.size(), 40u);
  EXPECT_EQ(poses[20].seq, poses[0].seq);  // the second pass starts again from the first frame
}

TEST_F(PoseReplay, RefusesWhatIsNotAPoseRecording) {
  test_host host;
  {
    stage_handle stage(host, "sensor.pose_replay", {{"file", (dir_ / "missing.ndjson").string()}});
    EXPECT_FALSE(stage.created());
    EXPECT_EQ(std::string(stage.error().message), "file: cannot open " + (dir_ / "missing.ndjson").string());
  }
  {
    const std::string file = write("bad.ndjson", "{\"type\":\"pose\",\"t\":1}\n");
    stage_handle stage(host, "sensor.pose_replay", {{"file", file}});
    EXPECT_FALSE(stage.created());
    EXPECT_EQ(std::string(stage.error().message), "file: " + file + ": line 1: a pose before the skeleton");
  }
  {
    pose_recording empty;
    empty.set_skeleton(small_skeleton());
    const std::string file = write("empty.ndjson", to_ndjson(empty));
    stage_handle stage(host, "sensor.pose_replay", {{"file", file}});
    EXPECT_FALSE(stage.created());
    EXPECT_EQ(std::string(stage.error().message), "file: " + file + ": the recording has no pose");
  }
}

}  // namespace pose_replay_tests
