#include "puppet_reference.hpp"

#include <gtest/gtest.h>

namespace marionette::synthesizer {
namespace {

double angle(const quat& q) { return 2.0 * std::atan2(q.vec().norm(), std::abs(q.w())); }
quat about(const vec3& axis, double a) { return quat(Eigen::AngleAxisd(a, axis)); }
// The turn about the vertical (ENU z) of a rotation.
double twist_about_up(const quat& q) { return 2.0 * std::atan2(q.z(), q.w()); }

TEST(PuppetReference, TheFirstSampleIsTheReference) {
  puppet_reference ref;
  EXPECT_FALSE(ref.reset(reset_mode::full));  // nothing to take yet
  const quat grip = about(vec3::UnitX(), 0.7);
  EXPECT_NEAR(angle(ref.relative(grip, 0.0)), 0.0, 1e-12);
  EXPECT_NEAR(angle(ref.relative(about(vec3::UnitZ(), 0.5) * grip, 0.01)), 0.5, 1e-12);
}

// A full reset takes the hand as it is: the relative rotation goes to none, over the blend time,
// starting with the next sample and without a jump.
TEST(PuppetReference, AFullResetBlendsToTheHandAsItIs) {
  puppet_reference ref(0.3);
  ref.relative(quat::Identity(), 0.0);
  const quat hand = about(vec3::UnitZ(), 0.8) * about(vec3::UnitX(), 0.4);
  const double before = angle(ref.relative(hand, 1.0));
  ASSERT_TRUE(ref.reset(reset_mode::full));
  const double first = angle(ref.relative(hand, 1.01));
  EXPECT_LT(first, before);        // it moves with the next sample
  EXPECT_GT(first, before * 0.9);  // and does not jump
  EXPECT_TRUE(ref.blending());
  EXPECT_NEAR(angle(ref.relative(hand, 1.31)), 0.0, 1e-9);
  EXPECT_FALSE(ref.blending());
}

// A heading reset takes only the turn about the vertical: the tilt stays.
TEST(PuppetReference, AHeadingResetKeepsTheTilt) {
  puppet_reference ref(0.0);
  ref.relative(quat::Identity(), 0.0);
  const quat hand = about(vec3::UnitZ(), 0.8) * about(vec3::UnitX(), 0.4);
  ref.relative(hand, 1.0);
  ASSERT_TRUE(ref.reset(reset_mode::heading));
  const quat r = ref.relative(hand, 1.01);
  EXPECT_NEAR(twist_about_up(r), 0.0, 1e-9);
  EXPECT_NEAR(angle(r), 0.4, 1e-9);
  // Later turns are measured from there.
  EXPECT_NEAR(twist_about_up(ref.relative(about(vec3::UnitZ(), 0.3) * hand, 1.02)), 0.3, 1e-9);
}

}  // namespace
}  // namespace marionette::synthesizer
