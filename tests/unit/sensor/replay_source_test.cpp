// sensor.replay and the recorder: files played as fast as possible and at real time, loops,
// a full host queue, and a live recording replayed sample for sample.
#include "sensor/replay_source.hpp"
#include "sensor/recorder.hpp"
#include "sensor/sample_writer.hpp"
#include "sensor/tcp_source.hpp"
#include "temp_dir.hpp"
#include "test_host.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

namespace marionette::sensor {
namespace {

using testing::stage_handle;
using testing::temp_dir;
using testing::test_host;

const std::string broad_file =
    std::string(MARIONETTE_SHARED_DIR) + "/data/broad/21_undisturbed_fast_combined.csv";

void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string csv_file(int count, double dt) {
  std::string text = "t,gx,gy,gz,ax,ay,az,buttons\n";
  for (int i = 0; i < count; ++i)
    text += std::to_string(i * dt) + ",0.01,0,0,0,0,9.8," + std::to_string(i >= count / 2 ? 1 : 0) + "\n";
  return text;
}

TEST(SensorReplay, BroadFileAsFastAsPossible) {
  test_host host;
  stage_handle stage(host, "sensor.replay", {{"file", broad_file}, {"rate", "max"}});
  ASSERT_TRUE(stage.created()) << stage.error().message;
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(
      host.wait_for([&] { return stage.object<replay_source>().finished(); }, std::chrono::seconds(30)));
  const auto samples = host.samples();
  ASSERT_EQ(samples.size(), 53612u);  // the README's row count for trial 21
  for (std::size_t i = 1; i < samples.size(); ++i) {
    ASSERT_GE(samples[i].t, samples[i - 1].t) << i;
    ASSERT_EQ(samples[i].seq, i);
  }
  EXPECT_EQ(samples[0].flags, MAR_IMU_HAS_MAG);
  EXPECT_EQ(host.gauge("connected"), 0.0);
}

// A recording spliced from parts (the demo's story.csv): each part after the first starts a new
// stream, maybe of another sensor, and so does each pass of a loop after the first (its last part
// joins its first). A loop of one recording is one sensor's: its passes keep what fusion learned.
TEST(SensorReplay, AHeaderInsideTheFileStartsANewStream) {
  temp_dir dir;
  write_text(dir.path() / "parts.csv",
             csv_file(4, 0.01) + "t,gx,gy,gz,ax,ay,az\n0.05,0,0,0,0,0,9.8\n0.06,0,0,0,0,0,9.8\n");
  write_text(dir.path() / "one.csv", csv_file(4, 0.01));
  const auto flags_of = [&](const char* file) {
    test_host host;
    stage_handle stage(host, "sensor.replay",
                       {{"file", (dir.path() / file).string()}, {"rate", "max"}, {"loop", true}});
    EXPECT_EQ(stage.start(), MAR_OK) << stage.error().message;
    EXPECT_TRUE(host.wait_for([&] { return host.samples().size() >= 12; }, std::chrono::seconds(10)));
    stage.stop();
    std::vector<uint32_t> flags;
    for (const auto& s : host.samples())
      flags.push_back(s.flags & (MAR_IMU_DISCONTINUITY | MAR_IMU_OTHER_SENSOR));
    flags.resize(12);
    return flags;
  };
  constexpr uint32_t other = MAR_IMU_DISCONTINUITY | MAR_IMU_OTHER_SENSOR;
  EXPECT_EQ(flags_of("parts.csv"), (std::vector<uint32_t>{0, 0, 0, 0, other, 0, other, 0, 0, 0, other, 0}));
  EXPECT_EQ(flags_of("one.csv"), (std::vector<uint32_t>{0, 0, 0, 0, MAR_IMU_DISCONTINUITY, 0, 0, 0,
                                                        MAR_IMU_DISCONTINUITY, 0, 0, 0}));
}

TEST(SensorReplay, RealTimeKeepsOrderAndCount) {
  temp_dir dir;
  write_text(dir / "short.csv", csv_file(30, 0.01));
  test_host host;
  stage_handle stage(host, "sensor.replay", {{"file", (dir / "short.csv").string()}, {"rate", "realtime"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return stage.object<replay_source>().finished(); }));
  const auto samples = host.samples();
  ASSERT_EQ(samples.size(), 30u);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    EXPECT_GT(samples[i].t, samples[i - 1].t);
    EXPECT_GE(samples[i].host_t, samples[i - 1].host_t);
  }
  EXPECT_EQ(samples[15].pressed, 1u);
}

TEST(SensorReplay, SpeedFactorAndLoopKeepTimeIncreasing) {
  temp_dir dir;
  write_text(dir / "loop.csv", csv_file(10, 0.01));
  test_host host;
  stage_handle stage(host, "sensor.replay",
                     {{"file", (dir / "loop.csv").string()}, {"rate", 4.0}, {"loop", true}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() >= 35; }));
  stage.stop();
  const auto samples = host.samples();
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_GT(samples[i].t, samples[i - 1].t) << i;
  EXPECT_NEAR(samples[10].t, 0.10, 1e-9);  // the second pass follows the first by one step
  EXPECT_NEAR(samples[20].t, 0.20, 1e-9);
  EXPECT_FALSE(stage.object<replay_source>().finished());
  // Each pass after the first starts with a discontinuity: the jump back to the file's start is
  // not a motion of the hand.
  for (std::size_t i = 0; i < samples.size(); ++i)
    EXPECT_EQ((samples[i].flags & MAR_IMU_DISCONTINUITY) != 0, i > 0 && i % 10 == 0) << i;
}

TEST(SensorReplay, FullQueueIsRetriedSoNothingIsLost) {
  temp_dir dir;
  write_text(dir / "q.csv", csv_file(50, 0.01));
  test_host host;
  host.refuse_next(25);
  stage_handle stage(host, "sensor.replay", {{"file", (dir / "q.csv").string()}, {"rate", "max"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return stage.object<replay_source>().finished(); }));
  EXPECT_EQ(host.sample_count(), 50u);
}

TEST(SensorReplay, JsonAndBinaryFilesByExtension) {
  temp_dir dir;
  std::string json, binary;
  for (int i = 0; i < 12; ++i) {
    mar_imu_sample s{};
    s.t = 0.5 + i * 0.02;
    s.seq = static_cast<uint64_t>(i);
    s.gyro[2] = 0.25 * i;
    s.accel[2] = 9.8;
    s.mag[0] = s.mag[1] = s.mag[2] = 30.0;
    s.flags = MAR_IMU_HAS_MAG;
    s.temperature = NAN;
    append_sample(wire_format::json, s, json);
    append_sample(wire_format::binary, s, binary);
  }
  write_text(dir / "r.jsonl", json);
  write_text(dir / "r.bin", binary);
  for (const char* name : {"r.jsonl", "r.bin"}) {
    test_host host;
    stage_handle stage(host, "sensor.replay", {{"file", (dir / name).string()}, {"rate", "max"}});
    ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
    ASSERT_TRUE(host.wait_for([&] { return stage.object<replay_source>().finished(); }));
    const auto samples = host.samples();
    ASSERT_EQ(samples.size(), 12u) << name;
    EXPECT_EQ(samples[11].gyro[2], 2.75) << name;
    EXPECT_EQ(samples[11].mag[1], 30.0) << name;
  }
}

TEST(SensorReplay, BadParams) {
  test_host host;
  {
    stage_handle stage(host, "sensor.replay", {{"file", "/nonexistent/x.csv"}});
    EXPECT_EQ(stage.error().code, MAR_BAD_PARAMS);
    EXPECT_STREQ(stage.error().message, "file: /nonexistent/x.csv is not a readable file");
  }
  {
    stage_handle stage(host, "sensor.replay", {{"file", broad_file}, {"rate", "fast"}});
    EXPECT_STREQ(stage.error().message, "rate: expected \"realtime\", \"max\" or a speed factor > 0");
  }
}

TEST(SensorRecorder, LiveSessionReplaysSampleForSample) {
  temp_dir dir;
  test_host live_host(dir.path().string());
  std::vector<mar_imu_sample> live;
  {
    stage_handle stage(live_host, "sensor.tcp", {{"listen", "127.0.0.1:0"}, {"record", "session.csv"}});
    ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
    boost::asio::io_context io;
    boost::asio::ip::tcp::socket client(io);
    client.connect({boost::asio::ip::make_address("127.0.0.1"), stage.object<tcp_source>().local_port()});
    std::string text = "t_ms,seq,gx_dps,gy_dps,gz_dps,ax_g,ay_g,az_g,mx,my,mz,temp_c,buttons\n";
    for (int i = 0; i < 200; ++i) {
      const double a = 0.1 * i;
      text += std::to_string(10 * i) + "," + std::to_string(i) + "," + std::to_string(100 * std::sin(a)) +
              ",1.1,-3.3,0.01," + std::to_string(std::cos(a)) + ",1," + (i % 3 ? "21.5,-3,40" : ",,") + "," +
              (i % 7 ? "25.25" : "") + "," + std::to_string((i / 50) % 2) + "\n";
    }
    boost::asio::write(client, boost::asio::buffer(text));
    ASSERT_TRUE(live_host.wait_for([&] { return live_host.sample_count() == 200; }));
    stage.stop();
    live = live_host.samples();
  }
  const std::filesystem::path file = dir / "session.csv";
  ASSERT_TRUE(std::filesystem::exists(file));

  test_host replay_host;
  stage_handle replay(replay_host, "sensor.replay", {{"file", file.string()}, {"rate", "max"}});
  ASSERT_EQ(replay.start(), MAR_OK) << replay.error().message;
  ASSERT_TRUE(replay_host.wait_for([&] { return replay.object<replay_source>().finished(); }));
  const auto replayed = replay_host.samples();
  ASSERT_EQ(replayed.size(), live.size());
  for (std::size_t i = 0; i < live.size(); ++i) {
    const mar_imu_sample &a = live[i], &b = replayed[i];
    ASSERT_EQ(a.t, b.t) << i;
    ASSERT_EQ(a.seq, b.seq) << i;
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(a.gyro[k], b.gyro[k]) << i;
      ASSERT_EQ(a.accel[k], b.accel[k]) << i;
      if (a.flags & MAR_IMU_HAS_MAG) {
        ASSERT_EQ(a.mag[k], b.mag[k]) << i;
      }
    }
    ASSERT_EQ(a.flags, b.flags) << i;
    if (a.flags & MAR_IMU_HAS_TEMPERATURE) {
      ASSERT_EQ(a.temperature, b.temperature) << i;
    }
    ASSERT_EQ(a.buttons, b.buttons) << i;
    ASSERT_EQ(a.pressed, b.pressed) << i;
    ASSERT_EQ(a.released, b.released) << i;
  }
}

TEST(SensorRecorder, StartStopFromAnyThread) {
  temp_dir dir;
  recorder rec;
  EXPECT_FALSE(rec.active());
  rec.start(dir / "sub" / "a.csv");
  mar_imu_sample s{};
  s.t = 1;
  s.temperature = NAN;
  std::thread writer([&] {
    for (int i = 0; i < 100; ++i) rec.write(s);
  });
  writer.join();
  EXPECT_EQ(rec.stop(), 100u);
  EXPECT_FALSE(rec.active());
  std::ifstream in(dir / "sub" / "a.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,seq,gx,gy,gz,ax,ay,az,mx,my,mz,buttons,temp_c");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "1,0,0,0,0,0,0,0,,,,0,");
  EXPECT_THROW(rec.start("/proc/nope/a.csv"), std::runtime_error);
}

}  // namespace
}  // namespace marionette::sensor
