// The OSC encoder against the OSC 1.0 specification's examples, byte for byte, and the decoder.
#include "sinks/osc.hpp"

#include <gtest/gtest.h>

#include <string>

namespace marionette::sinks::osc {
namespace {

std::string bytes(std::initializer_list<unsigned> values) {
  std::string out;
  for (unsigned v : values) out.push_back(static_cast<char>(v));
  return out;
}

TEST(Osc, SpecExampleOscillatorFrequency) {
  std::string out;
  message_writer(out, "/oscillator/4/frequency", "f").add(440.0f);
  // "/oscillator/4/frequency" + 1 NUL (24 bytes), ",f" + 2 NULs, 440.0 as 0x43dc0000.
  const std::string expected =
      bytes({0x2f, 0x6f, 0x73, 0x63, 0x69, 0x6c, 0x6c, 0x61, 0x74, 0x6f, 0x72, 0x2f, 0x34, 0x2f, 0x66, 0x72,
             0x65, 0x71, 0x75, 0x65, 0x6e, 0x63, 0x79, 0x00, 0x2c, 0x66, 0x00, 0x00, 0x43, 0xdc, 0x00, 0x00});
  EXPECT_EQ(out, expected);
}

TEST(Osc, SpecExampleFooWithFiveArguments) {
  std::string out;
  message_writer(out, "/foo", "iisff")
      .add(int32_t{1000})
      .add(int32_t{-1})
      .add("hello")
      .add(1.234f)
      .add(5.678f);
  const std::string expected = bytes({0x2f, 0x66, 0x6f, 0x6f, 0x00, 0x00, 0x00, 0x00,  // "/foo"
                                      0x2c, 0x69, 0x69, 0x73, 0x66, 0x66, 0x00, 0x00,  // ",iisff"
                                      0x00, 0x00, 0x03, 0xe8,                          // 1000
                                      0xff, 0xff, 0xff, 0xff,                          // -1
                                      0x68, 0x65, 0x6c, 0x6c, 0x6f, 0x00, 0x00, 0x00,  // "hello"
                                      0x3f, 0x9d, 0xf3, 0xb6,                          // 1.234
                                      0x40, 0xb5, 0xb2, 0x2d});                        // 5.678
  EXPECT_EQ(out, expected);
}

TEST(Osc, StringOfFourBytesGetsFourNuls) {
  std::string out;
  message_writer(out, "/abc", "s").add("four");
  EXPECT_EQ(out, std::string("/abc\0\0\0\0,s\0\0four\0\0\0\0", 20));
}

TEST(Osc, BundleLayoutAndRoundTrip) {
  std::string out;
  bundle_writer bundle(out);
  bundle.message("/VMC/Ext/OK", "i").add(int32_t{1});
  bundle.message("/a", "sf").add("root").add(-0.5f);
  bundle.finish();
  // "#bundle\0", time tag 1 ("immediately"), then size 20 and the first message.
  ASSERT_GE(out.size(), 24u);
  EXPECT_EQ(out.substr(0, 16), std::string("#bundle\0\0\0\0\0\0\0\0\1", 16));
  EXPECT_EQ(out.substr(16, 4), std::string("\0\0\0\x14", 4));
  EXPECT_EQ(out.size(), 16u + (4 + 20) + (4 + 20));  // "/a" ",sf" "root" f = 4 + 4 + 8 + 4

  const auto messages = decode_packet(out);
  ASSERT_TRUE(messages.has_value());
  ASSERT_EQ(messages->size(), 2u);
  EXPECT_EQ((*messages)[0].address, "/VMC/Ext/OK");
  ASSERT_EQ((*messages)[0].arguments.size(), 1u);
  EXPECT_EQ(std::get<int32_t>((*messages)[0].arguments[0]), 1);
  EXPECT_EQ((*messages)[1].address, "/a");
  EXPECT_EQ(std::get<std::string>((*messages)[1].arguments[0]), "root");
  EXPECT_EQ(std::get<float>((*messages)[1].arguments[1]), -0.5f);
}

TEST(Osc, DecodesTheSpecExample) {
  std::string out;
  message_writer(out, "/foo", "iisff")
      .add(int32_t{1000})
      .add(int32_t{-1})
      .add("hello")
      .add(1.234f)
      .add(5.678f);
  const auto messages = decode_packet(out);
  ASSERT_TRUE(messages.has_value());
  ASSERT_EQ(messages->size(), 1u);
  const auto& args = (*messages)[0].arguments;
  ASSERT_EQ(args.size(), 5u);
  EXPECT_EQ(std::get<int32_t>(args[0]), 1000);
  EXPECT_EQ(std::get<int32_t>(args[1]), -1);
  EXPECT_EQ(std::get<std::string>(args[2]), "hello");
  EXPECT_EQ(std::get<float>(args[3]), 1.234f);
  EXPECT_EQ(std::get<float>(args[4]), 5.678f);
}

TEST(Osc, DecoderRejectsMalformedPackets) {
  std::string good;
  message_writer(good, "/foo", "is").add(int32_t{7}).add("x");
  EXPECT_TRUE(decode_packet(good).has_value());
  EXPECT_FALSE(decode_packet("").has_value());
  EXPECT_FALSE(decode_packet(good.substr(0, good.size() - 4)).has_value());                 // missing string
  EXPECT_FALSE(decode_packet(good + std::string(4, '\0')).has_value());                     // trailing bytes
  EXPECT_FALSE(decode_packet(std::string("foo\0,i\0\0\0\0\0\1", 12)).has_value());          // no leading '/'
  EXPECT_FALSE(decode_packet(std::string("/foo\0\0\0\0i\0\0\0\0\0\0\1", 16)).has_value());  // no ','
  EXPECT_FALSE(decode_packet(std::string("/foo\0\0\0\0,d\0\0\0\0\0\1", 16)).has_value());   // type 'd'
  EXPECT_FALSE(decode_packet(std::string("/foo\0\0\0", 7)).has_value());                    // not 4-aligned
  // A bundle whose element size runs past the end.
  std::string bundle;
  bundle_writer b(bundle);
  b.message("/x", "i").add(int32_t{1});
  b.finish();
  bundle[19] = 0x40;
  EXPECT_FALSE(decode_packet(bundle).has_value());
}

}  // namespace
}  // namespace marionette::sinks::osc
