#include "retarget.hpp"

#include <gtest/gtest.h>

#include "motion_metrics.hpp"
#include "shared_clips.hpp"

namespace marionette::synthesizer {
namespace {

using testing::bandai;
using testing::cmu;

TEST(SynthesizerRetarget, PicksTheNameMapOfEachSkeleton) {
  EXPECT_EQ(retarget(load_bvh_file(bandai("kick_normal_001"))).profile, "bandai");
  EXPECT_EQ(retarget(load_bvh_file(cmu("02_01"))).profile, "cmu");
  EXPECT_EQ(retarget(load_bvh_file(cmu("131_01"))).profile, "cmu-3dsmax");
}

TEST(SynthesizerRetarget, FirstFrameStandsUprightFacingPlusZOnTheFloor) {
  for (const std::string& path :
       {bandai("kick_normal_001"), bandai("walk_happy_002"), cmu("02_01"), cmu("131_01")}) {
    const avatar_clip& clip = testing::retargeted(path);
    const auto p = avatar_positions(clip.frames[0]);
    EXPECT_GT(p[head].y(), 1.3) << path;  // head above the chest
    EXPECT_GT(p[head].y(), p[chest].y()) << path;
    EXPECT_GT(p[left_upper_leg].x(), p[right_upper_leg].x()) << path;  // left is +X when facing +Z
    EXPECT_NEAR(p[hips].x(), 0.0, 1e-9) << path;
    EXPECT_NEAR(p[hips].z(), 0.0, 1e-9) << path;
    const double lowest = std::min(p[left_toes].y(), p[right_toes].y());
    EXPECT_NEAR(lowest, 0.0, 0.12) << path;
    // Knees bend forward: the knee is in front of the hip-ankle line, not behind it.
    EXPECT_GT(p[left_lower_leg].z() - 0.5 * (p[left_upper_leg].z() + p[left_foot].z()), -0.03) << path;
  }
}

TEST(SynthesizerRetarget, WalksMoveForwardAndKeepBoneLengths) {
  for (const std::string& path : {bandai("walk_normal_001"), cmu("02_01")}) {
    const avatar_clip& clip = testing::retargeted(path);
    EXPECT_GT(clip.frames.back().root.z(), 1.0) << path;  // walked forward (+Z)
    EXPECT_LT(bone_length_change(clip), 1e-12);
  }
}

TEST(SynthesizerRetarget, AvatarBvhRetargetsToItself) {
  const avatar_clip& clip = testing::retargeted(bandai("punch_normal_001"));
  const bvh_motion written = parse_bvh(write_bvh(to_bvh(clip)));
  const retarget_result again = retarget(written);
  EXPECT_EQ(again.profile, "avatar");
  EXPECT_LT(max_rotation_difference_deg(clip, again.clip), 1e-5);
  EXPECT_LT((clip.frames[100].root - again.clip.frames[100].root).norm(), 1e-8);
}

TEST(SynthesizerRetarget, UnknownSkeletonNamesTheMissingJoints) {
  const bvh_motion m = parse_bvh(
      "HIERARCHY\nROOT Pelvis\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n End Site\n {\n  "
      "OFFSET 0 1 "
      "0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n");
  try {
    retarget(m);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("missing joints: Hips"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace marionette::synthesizer
