#include "style_synthesis.hpp"

#include <gtest/gtest.h>

#include <ostream>
#include <string>

#include "shared_clips.hpp"

namespace marionette::synthesizer {
namespace {

using testing::bandai;
using testing::retargeted;

const std::vector<int> right_leg{right_upper_leg, right_lower_leg, right_foot, right_toes};

joint_limits database_limits() {
  std::vector<const avatar_clip*> clips;
  for (const char* take :
       {"kick_normal_001", "punch_normal_001", "walk_normal_001", "walk_happy_002", "walk_angry_001"})
    clips.push_back(&retargeted(bandai(take)));
  return limits_from_clips(clips);
}

TEST(SynthesizerStyle, AlphaOneWithAllComponentsReconstructsTheClip) {
  for (const char* take : {"kick_normal_001", "walk_angry_001"}) {
    const avatar_clip& clip = retargeted(bandai(take));
    const avatar_clip& style = retargeted(bandai("walk_happy_002"));
    synthesis_settings s;
    s.alpha = 1.0;
    s.ica.max_reconstruction_error = 0.0;  // all components
    s.components = 12;
    const synthesis_result r =
        synthesize(clip, right_leg, joint_curves(style, right_leg), database_limits(), s);
    EXPECT_EQ(r.clip_model.components(), 12);
    EXPECT_LT(max_rotation_difference_deg(clip, r.motion), 1e-6) << take;
    // Truncated PCA too: what was removed is added back.
    s.ica.max_reconstruction_error = 3.0;
    const synthesis_result t =
        synthesize(clip, right_leg, joint_curves(style, right_leg), database_limits(), s);
    EXPECT_LT(t.clip_model.components(), 12);
    EXPECT_LT(max_rotation_difference_deg(clip, t.motion), 1e-6) << take;
  }
}

TEST(SynthesizerStyle, BlendingChangesTheMappedJointsOnly) {
  const avatar_clip& kick = retargeted(bandai("kick_normal_001"));
  const avatar_clip& style = retargeted(bandai("punch_normal_002"));
  synthesis_settings s;
  s.alpha = 0.25;
  s.keep_contacts = false;
  const synthesis_result r =
      synthesize(kick, right_leg, joint_curves(style, right_leg), database_limits(), s);
  double moved = 0.0, other = 0.0;
  for (size_t f = 0; f < kick.frames.size(); ++f)
    for (int b = 0; b < bone_count; ++b) {
      const double d =
          rotation_distance(kick.frames[f].rotation[b], r.motion.frames[f].rotation[b]) * deg_per_rad;
      (std::find(right_leg.begin(), right_leg.end(), b) != right_leg.end() ? moved : other) =
          std::max(std::find(right_leg.begin(), right_leg.end(), b) != right_leg.end() ? moved : other, d);
    }
  EXPECT_GT(moved, 5.0);
  EXPECT_LT(other, 1e-9);  // only rounding on the other bones
}

struct metric_case {
  const char* clip;
  const char* style;
  double alpha;
  const char* group;
};

// What gtest prints for a case (otherwise the struct's bytes, pointers included).
void PrintTo(const metric_case& c, std::ostream* os) {
  *os << c.clip << " with " << c.style << " at alpha " << c.alpha << " on " << c.group;
}

class SynthesizerStyleMetrics : public ::testing::TestWithParam<metric_case> {};

TEST_P(SynthesizerStyleMetrics, LimitsBonesJerkAndFootSliding) {
  const metric_case c = GetParam();
  const avatar_clip& clip = retargeted(bandai(c.clip));
  const avatar_clip& style = retargeted(bandai(c.style));
  synthesis_settings s;
  s.alpha = c.alpha;
  const joint_limits limits = database_limits();
  const std::vector<int> bones = *resolve_joints({c.group}, nullptr);
  const synthesis_result r = synthesize(clip, bones, joint_curves(style, bones), limits, s);
  // zero joint-limit violations after post-processing
  EXPECT_EQ(r.limit_violations, 0);
  // rotation-only edits: bone lengths unchanged
  EXPECT_LT(bone_length_change(r.motion), 1e-12);
  // smoothness: no more than 1.5x the larger input after time alignment
  const avatar_clip aligned_style = resample_clip(style, int(clip.frames.size()));
  const double input_jerk = std::max(end_effector_rms_jerk(clip), end_effector_rms_jerk(aligned_style));
  EXPECT_LE(end_effector_rms_jerk(r.motion), 1.5 * input_jerk);
  // foot sliding during the source's contacts no worse than the source's
  const auto contacts = detect_contacts(clip);
  EXPECT_LE(foot_sliding(r.motion, contacts), foot_sliding(clip, contacts) + 1e-12);
  // and the edit did something
  EXPECT_GT(max_rotation_difference_deg(clip, r.motion), 2.0);
}

INSTANTIATE_TEST_SUITE_P(
    SharedClips, SynthesizerStyleMetrics,
    ::testing::Values(metric_case{"kick_normal_001", "walk_angry_001", 0.5, "rightLeg"},
                      metric_case{"walk_happy_002", "walk_angry_001", 0.0, "rightLeg"},
                      metric_case{"walk_normal_001", "walk_tired_002", 0.25, "leftLeg"},
                      metric_case{"punch_normal_001", "kick_normal_001", 0.75, "rightArm"},
                      metric_case{"kick_normal_001", "punch_normal_002", 0.25, "torsoHead"}),
    // e.g. kick_normal_001_with_walk_angry_001_at_50_on_rightLeg
    [](const ::testing::TestParamInfo<metric_case>& info) {
      return std::string(info.param.clip) + "_with_" + info.param.style + "_at_" +
             std::to_string(static_cast<int>(info.param.alpha * 100)) + "_on_" + info.param.group;
    });

TEST(SynthesizerStyle, LimitsWouldBeCrossedWithoutPostProcessing) {
  const avatar_clip& clip = retargeted(bandai("walk_happy_002"));
  const avatar_clip& style = retargeted(bandai("kick_normal_001"));
  synthesis_settings s;
  s.alpha = 0.0;
  s.components = 3;
  s.apply_limits = false;
  s.apply_dof = false;
  s.keep_contacts = false;
  const synthesis_result r =
      synthesize(clip, right_leg, joint_curves(style, right_leg), database_limits(), s);
  EXPECT_GT(r.limit_violations_before, 0);
  EXPECT_GT(r.limit_violations, 0);
  s.apply_limits = s.apply_dof = true;
  EXPECT_EQ(
      synthesize(clip, right_leg, joint_curves(style, right_leg), database_limits(), s).limit_violations, 0);
}

TEST(SynthesizerStyle, TimeAlignmentStretchesAndSpeedPlaysFaster) {
  Eigen::MatrixXd c(1, 5);
  c << 0, 1, 2, 3, 4;
  const Eigen::MatrixXd stretched = align_in_time(c, 9);
  for (int i : {0, 2, 3, 4, 5, 6, 8})
    EXPECT_NEAR(stretched(0, i), 0.5 * i, 1e-12);  // Catmull-Rom is exact on lines
  const Eigen::MatrixXd fast = align_in_time(c, 9, 2.0);
  EXPECT_NEAR(fast(0, 2), 2.0, 1e-12);
  EXPECT_NEAR(fast(0, 8), 4.0, 1e-12);  // ended early and holds
}

}  // namespace
}  // namespace marionette::synthesizer
