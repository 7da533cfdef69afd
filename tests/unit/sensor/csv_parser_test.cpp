#include "sensor/csv_parser.hpp"

#include "test_host.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace marionette::sensor {
namespace {

using testing::collecting_receiver;

collecting_receiver parse_csv(const std::string& text, parser_settings settings = {}) {
  csv_parser parser(settings);
  collecting_receiver out;
  parser.feed(text, 100.0, out);
  parser.finish(100.0, out);
  return out;
}

TEST(SensorCsv, DefaultColumnsInSiUnits) {
  const auto out = parse_csv("0.01,0.1,-0.2,0.3,0.5,-0.25,9.81,20.5,-3,-40.25,1\n");
  ASSERT_EQ(out.samples.size(), 1u);
  const mar_imu_sample& s = out.samples[0];
  EXPECT_EQ(s.t, 0.01);
  EXPECT_EQ(s.host_t, 100.0);
  EXPECT_EQ(s.seq, 0u);
  EXPECT_EQ(s.gyro[0], 0.1);
  EXPECT_EQ(s.gyro[1], -0.2);
  EXPECT_EQ(s.gyro[2], 0.3);
  EXPECT_EQ(s.accel[0], 0.5);
  EXPECT_EQ(s.accel[1], -0.25);
  EXPECT_EQ(s.accel[2], 9.81);
  EXPECT_EQ(s.mag[0], 20.5);
  EXPECT_EQ(s.mag[1], -3.0);
  EXPECT_EQ(s.mag[2], -40.25);
  EXPECT_EQ(s.buttons, 1u);
  EXPECT_EQ(s.pressed, 1u);
  EXPECT_EQ(s.released, 0u);
  EXPECT_EQ(s.flags, MAR_IMU_HAS_MAG);
  EXPECT_TRUE(std::isnan(s.temperature));
  EXPECT_TRUE(out.drops.empty());
}

TEST(SensorCsv, SevenAndTenFieldLines) {
  const auto out = parse_csv("1,0,0,0,0,0,9.8\n2,0,0,0,0,0,9.8,1,2,3\n");
  ASSERT_EQ(out.samples.size(), 2u);
  EXPECT_EQ(out.samples[0].flags, 0u);
  EXPECT_TRUE(std::isnan(out.samples[0].mag[0]));
  EXPECT_EQ(out.samples[0].buttons, 0u);
  EXPECT_EQ(out.samples[1].flags, MAR_IMU_HAS_MAG);
  EXPECT_EQ(out.samples[1].mag[2], 3.0);
  EXPECT_EQ(out.samples[1].seq, 1u);
}

TEST(SensorCsv, HeaderReordersAndConvertsUnits) {
  const auto out = parse_csv(
      "t_ms,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,mx_gauss,my_gauss,mz_gauss,temp_c,buttons\n"
      "1500,0,0,1,180,-90,0,0.2,0,-0.4,24.5,1\n");
  ASSERT_EQ(out.samples.size(), 1u) << out.drops_total();
  const mar_imu_sample& s = out.samples[0];
  EXPECT_DOUBLE_EQ(s.t, 1.5);
  EXPECT_DOUBLE_EQ(s.accel[2], 9.80665);
  EXPECT_DOUBLE_EQ(s.gyro[0], M_PI);
  EXPECT_DOUBLE_EQ(s.gyro[1], -M_PI / 2);
  EXPECT_DOUBLE_EQ(s.mag[0], 20.0);
  EXPECT_DOUBLE_EQ(s.mag[2], -40.0);
  EXPECT_EQ(s.temperature, 24.5);
  EXPECT_EQ(s.flags, MAR_IMU_HAS_MAG | MAR_IMU_HAS_TEMPERATURE);
}

TEST(SensorCsv, HeaderWithoutTimeOrMagUsesHostTime) {
  const auto out = parse_csv("gx,gy,gz,ax_ms2,ay_ms2,az_ms2\n0.1,0.2,0.3,1,2,3\n");
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_EQ(out.samples[0].t, 100.0);
  EXPECT_EQ(out.samples[0].flags, MAR_IMU_HOST_TIME);
  EXPECT_TRUE(std::isnan(out.samples[0].mag[1]));
}

TEST(SensorCsv, SecondsMicrosecondsNanoteslaAndSequence) {
  const auto out = parse_csv(
      "seq,t_us,gx_rads,gy,gz,ax,ay,az,mx_nt,my_ut,mz\n7,2500000,0,0,0,0,0,1,1000,1,1\n9,2510000,0,0,0,0,0,1,"
      "1,1,1\n");
  ASSERT_EQ(out.samples.size(), 2u);
  EXPECT_EQ(out.samples[0].seq, 7u);
  EXPECT_DOUBLE_EQ(out.samples[0].t, 2.5);
  EXPECT_DOUBLE_EQ(out.samples[0].mag[0], 1.0);
  EXPECT_EQ(out.samples[1].seq, 9u);
  EXPECT_EQ(out.gaps, 1u);
  EXPECT_EQ(out.missing, 1u);
}

TEST(SensorCsv, MilliGAndMilliGauss) {
  const auto out = parse_csv(
      "t,gx,gy,gz,ax_mg,ay_mg,az_mg,mx_mgauss,my_mgauss,mz_mgauss\n0,0,0,0,-500,0,1000,200,0,-400\n");
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_DOUBLE_EQ(out.samples[0].accel[0], -0.5 * 9.80665);
  EXPECT_DOUBLE_EQ(out.samples[0].accel[2], 9.80665);
  EXPECT_DOUBLE_EQ(out.samples[0].mag[0], 20.0);
  EXPECT_DOUBLE_EQ(out.samples[0].mag[2], -40.0);
}

TEST(SensorCsv, EmptyMagCellsMeanNoMagnetometer) {
  const auto out = parse_csv("1,0,0,0,0,0,9.8,,,,0\n");
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_EQ(out.samples[0].flags, 0u);
}

TEST(SensorCsv, InvalidHeadersAreMalformedAndKeepTheLayout) {
  const char* bad[] = {
      "t,gx,gy,gz,ax,ay\n",           // no az
      "t,gx_rpm,gy,gz,ax,ay,az\n",    // unknown unit
      "t,gx,gx,gy,gz,ax,ay,az\n",     // duplicate
      "t,gx,gy,gz,ax,ay,az,mx,my\n",  // incomplete magnetometer
  };
  for (const char* header : bad) {
    const auto out = parse_csv(std::string(header) + "1,0,0,0,0,0,9.8,1,2,3\n");
    EXPECT_EQ(out.drops.at("malformed"), 1u) << header;
    ASSERT_EQ(out.samples.size(), 1u) << header;  // read with the default layout
    EXPECT_EQ(out.samples[0].mag[0], 1.0);
  }
}

TEST(SensorCsv, InARecordingAHeaderAfterRowsStartsANewStream) {
  parser_settings split;
  split.headers_split_streams = true;
  const std::string text =
      "t,gx,gy,gz,ax,ay,az\n1,0,0,0,0,0,9.8\n2,0,0,0,0,0,9.8\n"
      "t,gx,gy,gz,ax,ay,az,mx,my,mz\n3,0,0,0,0,0,9.8,1,2,3\n4,0,0,0,0,0,9.8,1,2,3\n"
      "t,gx,gy,gz,ax,ay,az\nt,gx,gy,gz,ax,ay,az\n5,0,0,0,0,0,9.8\n";
  const auto out = parse_csv(text, split);
  ASSERT_EQ(out.samples.size(), 5u);
  // the first header is the file's own: no new stream before its first row
  EXPECT_EQ(out.samples[0].flags & MAR_IMU_DISCONTINUITY, 0u);
  EXPECT_EQ(out.samples[1].flags & MAR_IMU_DISCONTINUITY, 0u);
  EXPECT_EQ(out.samples[2].flags, MAR_IMU_HAS_MAG | MAR_IMU_DISCONTINUITY | MAR_IMU_OTHER_SENSOR);
  EXPECT_EQ(out.samples[3].flags, MAR_IMU_HAS_MAG);
  EXPECT_NE(out.samples[4].flags & MAR_IMU_DISCONTINUITY, 0u);  // two headers in a row: one restart
  // A live stream's repeated header (UDP repeats it every 100 datagrams) changes only the layout.
  for (const auto& s : parse_csv(text).samples) EXPECT_EQ(s.flags & MAR_IMU_DISCONTINUITY, 0u);
}

TEST(SensorCsv, UnknownColumnsAreIgnored) {
  const auto out = parse_csv("t,label,gx,gy,gz,ax,ay,az\n0.5,fist,1,2,3,4,5,6\n");
  ASSERT_EQ(out.samples.size(), 1u);
  EXPECT_EQ(out.samples[0].gyro[0], 1.0);
  EXPECT_EQ(out.samples[0].accel[2], 6.0);
}

TEST(SensorCsv, EveryRejectionReasonIsCounted) {
  parser_settings settings;
  settings.max_line = 64;
  const std::string text =
      "1,0,0,0,0,0,9.8\n"            // good
      "2,0,0,0,0,0\n"                // malformed: 6 fields
      "3,0,0,x,0,0,9.8\n"            // malformed: not a number
      "4,0,0,0,0,0,9.8,1,2,3,1.5\n"  // malformed: buttons not an integer
      "hello world\n"                // malformed: text
      "5,nan,0,0,0,0,9.8\n"          // not_finite
      "6,0,inf,0,0,0,9.8\n"          // not_finite
      "7,0,0,0,0,0,9.8,inf,0,0\n"    // not_finite (mag)
      "8,35,0,0,0,0,9.8\n"           // out_of_range: 35 rad/s > 2000 dps
      "9,0,0,0,0,0,157\n"            // out_of_range: > 16 g
      "10,0,0,0,0,0,9.8,5000,0,0\n"  // out_of_range: mag
      "0.5,0,0,0,0,0,9.8\n"          // time_backwards
      + std::string(100, '1') +
      "\n"  // overlong_line
      "# a comment\n"
      "\n"
      "11,0,0,0,0,0,9.8\r\n";  // good, CRLF
  const auto out = parse_csv(text, settings);
  EXPECT_EQ(out.samples.size(), 2u);
  EXPECT_EQ(out.drops.at("malformed"), 4u);
  EXPECT_EQ(out.drops.at("not_finite"), 3u);
  EXPECT_EQ(out.drops.at("out_of_range"), 3u);
  EXPECT_EQ(out.drops.at("time_backwards"), 1u);
  EXPECT_EQ(out.drops.at("overlong_line"), 1u);
  EXPECT_EQ(out.samples[1].t, 11.0);
  EXPECT_EQ(out.samples[1].seq, 1u);
}

TEST(SensorCsv, RangeLimitsAreConfigurable) {
  parser_settings settings;
  settings.limits.gyro_dps = 250;
  settings.limits.accel_g = 2;
  const auto out = parse_csv("1,4.3,0,0,0,0,9.8\n2,4.4,0,0,0,0,9.8\n3,0,0,0,0,0,19.7\n", settings);
  ASSERT_EQ(out.samples.size(), 1u);  // 4.3 rad/s < 250 dps = 4.363 rad/s < 4.4
  EXPECT_EQ(out.drops.at("out_of_range"), 2u);
}

TEST(SensorCsv, ButtonEdges) {
  const auto out = parse_csv(
      "1,0,0,0,0,0,9.8,0,0,0,0\n2,0,0,0,0,0,9.8,0,0,0,3\n3,0,0,0,0,0,9.8,0,0,0,2\n4,0,0,0,0,0,9.8,0,0,0,0\n");
  ASSERT_EQ(out.samples.size(), 4u);
  EXPECT_EQ(out.samples[1].pressed, 3u);
  EXPECT_EQ(out.samples[1].released, 0u);
  EXPECT_EQ(out.samples[2].pressed, 0u);
  EXPECT_EQ(out.samples[2].released, 1u);
  EXPECT_EQ(out.samples[3].released, 2u);
  EXPECT_EQ(out.samples[3].buttons, 0u);
}

TEST(SensorCsv, SplitAtEveryByteBoundaryGivesTheSameSamples) {
  const std::string text =
      "t,gx_dps,gy_dps,gz_dps,ax_g,ay_g,az_g,buttons\n0.01,1,2,3,0,0,1,0\nbad line\n0.02,4,5,6,0,0,1,1\n"
      "0.03,7,8,9,0,0.5,1,0\n";
  const auto whole = parse_csv(text);
  ASSERT_EQ(whole.samples.size(), 3u);
  for (std::size_t a = 0; a <= text.size(); ++a) {
    for (std::size_t b = a; b <= text.size(); b += 7) {
      csv_parser parser({});
      collecting_receiver out;
      parser.feed(std::string_view(text).substr(0, a), 100.0, out);
      parser.feed(std::string_view(text).substr(a, b - a), 100.0, out);
      parser.feed(std::string_view(text).substr(b), 100.0, out);
      parser.finish(100.0, out);
      ASSERT_EQ(out.samples.size(), 3u) << a << " " << b;
      EXPECT_EQ(out.drops, whole.drops);
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(out.samples[i].t, whole.samples[i].t);
        EXPECT_EQ(out.samples[i].gyro[2], whole.samples[i].gyro[2]);
        EXPECT_EQ(out.samples[i].pressed, whole.samples[i].pressed);
      }
    }
  }
}

TEST(SensorCsv, GarbageForeverKeepsTheBufferBounded) {
  parser_settings settings;
  settings.max_line = 128;
  csv_parser parser(settings);
  collecting_receiver out;
  const std::string junk(1000, 'z');  // no newline, ever
  for (int i = 0; i < 10000; ++i) {
    parser.feed(junk, 1.0, out);
    ASSERT_LE(parser.buffered(), settings.max_line + 1);
  }
  EXPECT_EQ(out.drops.at("overlong_line"), 1u);
  parser.feed("\n1,0,0,0,0,0,9.8\n", 1.0, out);
  EXPECT_EQ(out.samples.size(), 1u);  // recovers at the next newline
}

TEST(SensorCsv, BroadFileReadsWithItsHeader) {
  const std::string path =
      std::string(MARIONETTE_SHARED_DIR) + "/data/broad/02_undisturbed_slow_rotation_B.csv";
  std::FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr) << path;
  csv_parser parser({});
  collecting_receiver out;
  char chunk[8192];
  std::size_t n;
  while ((n = std::fread(chunk, 1, sizeof chunk, f)) > 0) parser.feed(std::string_view(chunk, n), 0.0, out);
  std::fclose(f);
  parser.finish(0.0, out);
  EXPECT_EQ(out.samples.size(), 53240u);  // the README's row count
  EXPECT_EQ(out.drops_total(), 0u);
  // First row: 0.0000,0.00320,0.00320,0.00000,0.0870,0.1129,9.8503,0.406,16.163,-42.705,...
  const mar_imu_sample& s = out.samples.front();
  EXPECT_EQ(s.t, 0.0);
  EXPECT_EQ(s.gyro[0], 0.0032);
  EXPECT_EQ(s.accel[2], 9.8503);
  EXPECT_EQ(s.mag[2], -42.705);
  EXPECT_EQ(s.flags, MAR_IMU_HAS_MAG);
  EXPECT_NEAR(out.samples.back().t, 186.3, 0.05);
}

}  // namespace
}  // namespace marionette::sensor
