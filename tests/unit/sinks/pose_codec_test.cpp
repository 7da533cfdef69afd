// The MPOS binary pose layout (marionette/pose_codec.hpp): the bytes at their documented offsets,
// the round trip, and what the decoder refuses.
#include "sinks_test_support.hpp"

#include <gtest/gtest.h>
#include <marionette/pose_codec.hpp>

#include <cstring>

// A named namespace: these helpers stay out of the other files of a unity batch.
namespace pose_codec_tests {

using marionette::sinks::testing::test_pose;
namespace mpos = marionette::mpos;

uint16_t u16_at(const std::string& b, std::size_t at) {
  return static_cast<uint16_t>(static_cast<unsigned char>(b[at]) | static_cast<unsigned char>(b[at + 1])
                                                                       << 8);
}

TEST(PoseCodec, BytesSitAtTheirDocumentedOffsets) {
  const test_pose pose(0x0102030405060708ull, 2.5);
  const std::string b = mpos::encode(pose.frame);
  ASSERT_EQ(b.size(), 36u + 16u * 6u);
  EXPECT_EQ(b.substr(0, 4), "MPOS");
  EXPECT_EQ(u16_at(b, 4), 1u);
  EXPECT_EQ(u16_at(b, 6), 6u);
  EXPECT_EQ(static_cast<unsigned char>(b[8]), 0x08u);  // u64 seq, little-endian
  EXPECT_EQ(static_cast<unsigned char>(b[15]), 0x01u);
  double t = 0;
  std::memcpy(&t, b.data() + 16, 8);  // the test machines are little-endian
  EXPECT_EQ(t, 2.5);
  float first_bone_x = 0, first_bone_w = 0;
  std::memcpy(&first_bone_x, b.data() + 36, 4);
  std::memcpy(&first_bone_w, b.data() + 48, 4);
  EXPECT_EQ(first_bone_x, static_cast<float>(pose.rotations[0][1]));  // x y z w on the wire
  EXPECT_EQ(first_bone_w, static_cast<float>(pose.rotations[0][0]));
}

TEST(PoseCodec, RoundTripKeepsSeqTimeRootAndRotations) {
  const test_pose pose(812, 8.123456789012);
  const auto d = mpos::decode(mpos::encode(pose.frame));
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->seq, 812u);
  EXPECT_EQ(d->t, 8.123456789012);  // f64: the time survives exactly
  for (int k = 0; k < 3; ++k) EXPECT_EQ(d->root[k], static_cast<float>(pose.frame.root[k]));
  ASSERT_EQ(d->rotations.size(), pose.rotations.size());
  for (std::size_t i = 0; i < pose.rotations.size(); ++i) {
    EXPECT_EQ(d->rotations[i][0], static_cast<float>(pose.rotations[i][1]));
    EXPECT_EQ(d->rotations[i][1], static_cast<float>(pose.rotations[i][2]));
    EXPECT_EQ(d->rotations[i][2], static_cast<float>(pose.rotations[i][3]));
    EXPECT_EQ(d->rotations[i][3], static_cast<float>(pose.rotations[i][0]));
  }
}

TEST(PoseCodec, AppendsToWhatIsAlreadyThere) {
  const test_pose pose;
  std::string out = "prefix";
  mpos::encode(pose.frame, out);
  EXPECT_EQ(out.size(), 6 + mpos::frame_size(6));
  EXPECT_TRUE(mpos::decode(std::string_view(out).substr(6)).has_value());
}

TEST(PoseCodec, AFrameWithoutSkeletonHasNoBones) {
  test_pose pose;
  pose.frame.skeleton = nullptr;
  const std::string b = mpos::encode(pose.frame);
  EXPECT_EQ(b.size(), mpos::header_size);
  const auto d = mpos::decode(b);
  ASSERT_TRUE(d.has_value());
  EXPECT_TRUE(d->rotations.empty());
}

TEST(PoseCodec, DecoderRefusesWrongMagicVersionAndSize) {
  const test_pose pose;
  const std::string good = mpos::encode(pose.frame);
  std::string bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_FALSE(mpos::decode(bad_magic).has_value());
  std::string bad_version = good;
  bad_version[4] = 2;
  EXPECT_FALSE(mpos::decode(bad_version).has_value());
  EXPECT_FALSE(mpos::decode(good.substr(0, good.size() - 1)).has_value());
  EXPECT_FALSE(mpos::decode(good + "x").has_value());
  EXPECT_FALSE(mpos::decode(good.substr(0, 20)).has_value());
  EXPECT_FALSE(mpos::decode("").has_value());
}

}  // namespace pose_codec_tests
