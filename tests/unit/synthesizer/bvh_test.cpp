#include "bvh.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "shared_clips.hpp"

namespace marionette::synthesizer {
namespace {

using testing::bandai;
using testing::cmu;

TEST(SynthesizerBvh, LoadsEverySharedFileWithItsFramesAndRate) {
  const bvh_motion kick = load_bvh_file(bandai("kick_normal_001"));
  EXPECT_EQ(kick.joints.size(), 22u);
  EXPECT_EQ(kick.frame_count, 358);
  EXPECT_NEAR(kick.frame_time, 1.0 / 30.0, 1e-6);
  EXPECT_EQ(kick.channel_count, 132);
  const bvh_motion walk = load_bvh_file(cmu("02_01"));
  EXPECT_EQ(walk.frame_count, 343);
  EXPECT_NEAR(walk.frame_time, 0.008333, 1e-9);
  EXPECT_EQ(walk.joints[0].channels.size(), 6u);
  EXPECT_EQ(walk.joints[1].channels.size(), 3u);
  // Mixed CRLF and LF line endings.
  const bvh_motion stylised = load_bvh_file(cmu("131_01"));
  EXPECT_EQ(stylised.frame_count, 994);
  EXPECT_TRUE(stylised.joints[stylised.find("LeftToe")].has_end_site);
}

TEST(SynthesizerBvh, BandaiBonesAreNotDoubledByAbsolutePositionChannels) {
  const bvh_motion kick = load_bvh_file(bandai("kick_normal_001"));
  const int head = kick.find("Head");
  const int hips = kick.find("Hips");
  ASSERT_GE(head, 0);
  // Offsets only below the hips, the hips' own channels as the root translation: about 134 cm.
  const bvh_pose pose = bvh_forward_kinematics(kick, 0, {false, hips});
  EXPECT_GT(pose.position[head].y(), 125.0);
  EXPECT_LT(pose.position[head].y(), 145.0);
  // Adding every position channel to its offset (what the trap does) doubles the bones.
  const bvh_pose doubled = bvh_forward_kinematics(kick, 0, {true, -1});
  EXPECT_GT(doubled.position[head].y(), 250.0);
  // Bone lengths are the offsets' lengths on every frame.
  const int knee = kick.find("LowerLeg_R"), ankle = kick.find("Foot_R");
  for (int f = 0; f < kick.frame_count; f += 37) {
    const bvh_pose p = bvh_forward_kinematics(kick, f, {false, hips});
    EXPECT_NEAR((p.position[ankle] - p.position[knee]).norm(), kick.joints[ankle].offset.norm(), 1e-9);
  }
}

TEST(SynthesizerBvh, RotationCurvesAreUnwrapped) {
  for (const char* take : {"kick_normal_001", "walk_angry_001", "walk_tired_002"}) {
    const bvh_motion m = load_bvh_file(bandai(take));
    const bvh_motion raw = load_bvh_file(bandai(take), {.unwrap_rotations = false});
    double raw_jump = 0.0, jump = 0.0;
    for (const bvh_joint& j : m.joints)
      for (size_t k = 0; k < j.channels.size(); ++k) {
        if (j.channels[k] < bvh_channel::x_rotation) continue;
        const int c = j.first_channel + int(k);
        for (int f = 1; f < m.frame_count; ++f) {
          jump = std::max(jump, std::abs(m.value(f, c) - m.value(f - 1, c)));
          raw_jump = std::max(raw_jump, std::abs(raw.value(f, c) - raw.value(f - 1, c)));
        }
      }
    EXPECT_GT(raw_jump, 300.0) << take;
    EXPECT_LT(jump, 90.0) << take;
    // Same rotations either way.
    for (int f = 0; f < m.frame_count; f += 11)
      for (int j = 0; j < int(m.joints.size()); ++j)
        EXPECT_LT(rotation_distance(bvh_local_rotation(m, j, f), bvh_local_rotation(raw, j, f)), 1e-9);
  }
}

TEST(SynthesizerBvh, RoundTripIsIdenticalWithinFloatPrecision) {
  for (const std::string& path : {bandai("punch_normal_001"), cmu("02_01"), cmu("131_01")}) {
    const bvh_motion a = load_bvh_file(path);
    const bvh_motion b = parse_bvh(write_bvh(a));
    ASSERT_EQ(a.joints.size(), b.joints.size());
    ASSERT_EQ(a.frame_count, b.frame_count);
    EXPECT_NEAR(a.frame_time, b.frame_time, 1e-12);
    for (size_t j = 0; j < a.joints.size(); ++j) {
      EXPECT_EQ(a.joints[j].name, b.joints[j].name);
      EXPECT_EQ(a.joints[j].parent, b.joints[j].parent);
      EXPECT_EQ(a.joints[j].channels, b.joints[j].channels);
      EXPECT_LT((a.joints[j].offset - b.joints[j].offset).norm(), 1e-7);
    }
    for (size_t i = 0; i < a.values.size(); ++i)
      ASSERT_NEAR(a.values[i], b.values[i], 1e-7 * std::max(1.0, std::abs(a.values[i])))
          << path << " value " << i;
    // And a third pass is byte-identical to the second.
    EXPECT_EQ(write_bvh(b), write_bvh(parse_bvh(write_bvh(b))));
  }
}

std::string tiny(const std::string& motion_part) {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Yrotation "
         "Xrotation "
         "Zrotation\n  JOINT Knee\n  {\n    OFFSET 0 -1 0\n    CHANNELS 1 Xrotation\n    End Site\n    {\n   "
         "   "
         "OFFSET 0 -1 0\n    }\n  }\n}\n" +
         motion_part;
}

TEST(SynthesizerBvh, AnyChannelCountAndOrder) {
  const bvh_motion m =
      parse_bvh(tiny("MOTION\nFrames: 2\nFrame Time: 0.5\n0 1 0 90 0 0 45\n0 1 0 0 90 0 -45\n"));
  EXPECT_EQ(m.channel_count, 7);
  EXPECT_NEAR(m.frame_time, 0.5, 0.0);
  const quat r = bvh_local_rotation(m, 0, 0);
  EXPECT_LT(rotation_distance(r, axis_rotation(1, 90 * rad_per_deg)), 1e-12);
  const bvh_pose p = bvh_forward_kinematics(m, 1);
  EXPECT_NEAR(p.position[1].z(), -1.0, 1e-12);  // Rx(90) turns the knee's -Y offset to -Z
}

TEST(SynthesizerBvh, MalformedFilesNameTheLine) {
  auto line_of = [](const std::string& text) {
    try {
      parse_bvh(text);
    } catch (const bvh_error& e) {
      return std::pair<int, std::string>(e.line(), e.what());
    }
    return std::pair<int, std::string>(-1, "");
  };
  EXPECT_EQ(line_of(tiny("MOTION\nFrames: 2\nFrame Time: 0.5\n0 1 0 90 0 0 45\n0 1 zero 0 90 0 -45\n")),
            std::make_pair(20, std::string("line 20: expected a number for a channel value, got 'zero'")));
  EXPECT_EQ(line_of(tiny("MOTION\nFrames: 3\nFrame Time: 0.5\n0 1 0 90 0 0 45\n")).first, 20);
  EXPECT_EQ(line_of("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n  CHANNELS 1 Wrotation\n}\n"),
            std::make_pair(5, std::string("line 5: expected a number for OFFSET, got 'CHANNELS'")));
  EXPECT_EQ(line_of("HIERARCHY\r\nROOT Hips\r\n{\r\n  OFFSET 0 0 0\r\n  CHANNELS 1 Wrotation\r\n}\r\n"),
            std::make_pair(5, std::string("line 5: unknown channel 'Wrotation'")));
  EXPECT_EQ(line_of(tiny("MOTION\nFrames: 1\nFrame Time: 0\n0 1 0 90 0 0 45\n")),
            std::make_pair(18, std::string("line 18: Frame Time must be positive")));
}

}  // namespace
}  // namespace marionette::synthesizer
