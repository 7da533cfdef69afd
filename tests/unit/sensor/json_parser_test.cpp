#include "sensor/json_parser.hpp"

#include "test_host.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace marionette::sensor {
namespace {

using testing::collecting_receiver;

collecting_receiver parse_json(const std::string& text, parser_settings settings = {}) {
  json_parser parser(settings);
  collecting_receiver out;
  parser.feed(text, 50.0, out);
  parser.finish(50.0, out);
  return out;
}

TEST(SensorJson, FullObject) {
  const auto out = parse_json(
      R"({"t":1.25,"seq":7,"gyro":[0.1,0,-0.5],"accel":[0,0.5,9.81],"mag":[20,0,-40],"buttons":1,"temp":24.5})"
      "\n");
  ASSERT_EQ(out.samples.size(), 1u);
  const mar_imu_sample& s = out.samples[0];
  EXPECT_EQ(s.t, 1.25);
  EXPECT_EQ(s.host_t, 50.0);
  EXPECT_EQ(s.seq, 7u);
  EXPECT_EQ(s.gyro[0], 0.1);
  EXPECT_EQ(s.gyro[2], -0.5);
  EXPECT_EQ(s.accel[1], 0.5);
  EXPECT_EQ(s.accel[2], 9.81);
  EXPECT_EQ(s.mag[0], 20.0);
  EXPECT_EQ(s.mag[2], -40.0);
  EXPECT_EQ(s.buttons, 1u);
  EXPECT_EQ(s.pressed, 1u);
  EXPECT_EQ(s.temperature, 24.5);
  EXPECT_EQ(s.flags, MAR_IMU_HAS_MAG | MAR_IMU_HAS_TEMPERATURE);
}

TEST(SensorJson, MinimalObjectUsesHostTimeAndRunningSequence) {
  const auto out = parse_json(
      "{\"gyro\":[0,0,0],\"accel\":[0,0,9.8]}\n{\"gyro\":[0,0,0],\"accel\":[0,0,9.8],\"mag\":null}");
  ASSERT_EQ(out.samples.size(), 2u);
  EXPECT_EQ(out.samples[0].t, 50.0);
  EXPECT_EQ(out.samples[0].flags, MAR_IMU_HOST_TIME);
  EXPECT_TRUE(std::isnan(out.samples[0].mag[0]));
  EXPECT_TRUE(std::isnan(out.samples[0].temperature));
  EXPECT_EQ(out.samples[1].seq, 1u);
}

TEST(SensorJson, UnitSuffixes) {
  const auto out =
      parse_json(R"({"t_ms":2000,"gyro_dps":[90,0,0],"accel_g":[0,0,-1],"mag_gauss":[0.5,0,0],"temp_c":30})"
                 "\n");
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(out.samples[0].t, 2.0);
  EXPECT_DOUBLE_EQ(out.samples[0].gyro[0], M_PI / 2);
  EXPECT_DOUBLE_EQ(out.samples[0].accel[2], -9.80665);
  EXPECT_DOUBLE_EQ(out.samples[0].mag[0], 50.0);
  EXPECT_EQ(out.samples[0].temperature, 30.0);
}

TEST(SensorJson, EveryRejectionReasonIsCounted) {
  parser_settings settings;
  settings.max_line = 200;
  const std::string text = std::string(R"({"t":1,"gyro":[0,0,0],"accel":[0,0,9.8]})") + "\n" +
                           "not json\n"  // malformed
                           R"([1,2,3])"
                           "\n"  // malformed: not an object
                           R"({"t":2,"gyro":[0,0],"accel":[0,0,9.8]})"
                           "\n"  // malformed: 2 axes
                           R"({"t":2,"gyro":[0,0,"x"],"accel":[0,0,9.8]})"
                           "\n"  // malformed: string
                           R"({"t":2,"accel":[0,0,9.8]})"
                           "\n"  // malformed: no gyro
                           R"({"t":2,"gyro":[0,0,0],"accel":[0,0,9.8],"buttons":-1})"
                           "\n"  // malformed
                           R"({"t":2,"gyro":[0,0,1e999],"accel":[0,0,9.8]})"
                           "\n"  // not_finite or malformed
                           R"({"t":2,"gyro":[0,0,0],"accel":[0,0,200]})"
                           "\n"  // out_of_range
                           R"({"t":0.5,"gyro":[0,0,0],"accel":[0,0,9.8]})"
                           "\n"                                           // time_backwards
                           + "{\"t\":3," + std::string(300, ' ') + "}\n"  // overlong_line
                           + R"({"t":4,"gyro":[0,0,0],"accel":[0,0,9.8],"extra":{"x":1}})" + "\n";
  const auto out = parse_json(text, settings);
  ASSERT_EQ(out.samples.size(), 2u);
  EXPECT_EQ(out.samples[1].t, 4.0);
  EXPECT_EQ(out.drops.at("malformed") + out.drops.count("not_finite"), 7u);
  EXPECT_EQ(out.drops.at("out_of_range"), 1u);
  EXPECT_EQ(out.drops.at("time_backwards"), 1u);
  EXPECT_EQ(out.drops.at("overlong_line"), 1u);
}

TEST(SensorJson, SequenceGapsAreCounted) {
  const auto out = parse_json(R"({"seq":1,"gyro":[0,0,0],"accel":[0,0,9.8]})"
                              "\n"
                              R"({"seq":2,"gyro":[0,0,0],"accel":[0,0,9.8]})"
                              "\n"
                              R"({"seq":6,"gyro":[0,0,0],"accel":[0,0,9.8]})"
                              "\n");
  EXPECT_EQ(out.samples.size(), 3u);
  EXPECT_EQ(out.gaps, 1u);
  EXPECT_EQ(out.missing, 3u);
}

TEST(SensorJson, SplitAtEveryByteBoundary) {
  const std::string text = R"({"t":1,"gyro":[0.5,0,0],"accel":[0,0,9.8],"buttons":1})"
                           "\n"
                           R"({"t":2,"gyro":[0.25,0,0],"accel":[0,0,9.8],"buttons":0})"
                           "\n";
  for (std::size_t a = 0; a <= text.size(); ++a) {
    json_parser parser({});
    collecting_receiver out;
    parser.feed(std::string_view(text).substr(0, a), 1.0, out);
    parser.feed(std::string_view(text).substr(a), 1.0, out);
    parser.finish(1.0, out);
    ASSERT_EQ(out.samples.size(), 2u) << a;
    EXPECT_EQ(out.samples[1].gyro[0], 0.25);
    EXPECT_EQ(out.samples[1].released, 1u);
  }
}

}  // namespace
}  // namespace marionette::sensor
