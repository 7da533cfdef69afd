// sensor.serial through a real pseudo-terminal pair; the device path is a symlink that is moved
// to a new pty, as udev moves /dev/serial/by-id/... when a board is plugged in again.
#include "sensor/serial_source.hpp"
#include "temp_dir.hpp"
#include "test_host.hpp"

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

namespace marionette::sensor {
namespace {

using testing::stage_handle;
using testing::temp_dir;
using testing::test_host;

// One pty pair: the test writes on the master as the board would; the stage opens the slave.
struct pty_pair {
  int master = -1;
  std::string slave_name;
  pty_pair() {
    int slave = -1;
    char name[256];
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    slave_name = name;
    ::close(slave);
  }
  ~pty_pair() { close(); }
  void close() {
    if (master >= 0) ::close(master);
    master = -1;
  }
  void write(const std::string& text) const {
    std::size_t done = 0;
    while (done < text.size()) {
      const ssize_t n = ::write(master, text.data() + done, text.size() - done);
      if (n <= 0) throw std::runtime_error("write to pty failed");
      done += static_cast<std::size_t>(n);
    }
  }
};

void point_link(const std::filesystem::path& link, const std::string& target) {
  const std::filesystem::path tmp = link.string() + ".new";
  std::filesystem::remove(tmp);
  std::filesystem::create_symlink(target, tmp);
  std::filesystem::rename(tmp, link);
}

std::string lines(int first, int count) {
  std::string text;
  for (int i = first; i < first + count; ++i)
    text += std::to_string(i) + "," + std::to_string(i) + ",0,0,0,0,1,0,0,0,1\n";
  return text;
}

TEST(SensorSerial, ReadsAPtyAndReopensWhenTheDeviceComesBack) {
  temp_dir dir;
  const std::filesystem::path link = dir / "ttyIMU";
  auto first = std::make_unique<pty_pair>();
  point_link(link, first->slave_name);

  test_host host;
  stage_handle stage(host, "sensor.serial",
                     {{"device", link.string()},
                      {"baud", 115200},
                      {"reopen_s", 0.02},
                      {"format", "csv"},
                      {"gyro_range_dps", 4000}});
  ASSERT_TRUE(stage.created()) << stage.error().message;
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));
  first->write("t,gx,gy,gz,ax_g,ay_g,az_g,mx,my,mz,buttons\n" + lines(1, 20));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 20; }));

  first.reset();  // unplugged
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 0.0; }));
  pty_pair second;  // plugged in again, under a new pts number
  point_link(link, second.slave_name);
  ASSERT_TRUE(
      host.wait_for([&] { return host.counter("connections") == 2 && host.gauge("connected") == 1.0; }));
  second.write(lines(1, 20));  // the board restarted: default columns, its clock from 1 again
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 40; }));

  const auto samples = host.samples();
  EXPECT_DOUBLE_EQ(samples[0].accel[2], 9.80665);  // the header said g
  EXPECT_DOUBLE_EQ(samples[19].gyro[0], 20.0);
  EXPECT_DOUBLE_EQ(samples[19].t, 20.0);
  EXPECT_DOUBLE_EQ(samples[20].t, 1.0);         // the new source's clock
  EXPECT_DOUBLE_EQ(samples[20].accel[2], 1.0);  // a new source: default layout, m/s^2
  EXPECT_EQ(samples[20].pressed, 1u);
  EXPECT_EQ(host.counter("dropped", "time_backwards"), 0u);
}

// The other end stays open elsewhere (another process holding the pty master, a driver that
// keeps a node silent), so no read fails: the stage must notice from the path itself.
TEST(SensorSerial, NoticesTheDeviceGoneWithoutAReadErrorAndReopensItsReturn) {
  temp_dir dir;
  const std::filesystem::path link = dir / "ttyHELD";
  pty_pair first;
  const int held = ::dup(first.master);  // keeps the line up after the board's own close
  point_link(link, first.slave_name);

  test_host host;
  stage_handle stage(host, "sensor.serial", {{"device", link.string()}, {"reopen_s", 0.02}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));
  first.write(lines(1, 5));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 5; }));

  first.close();
  std::filesystem::remove(link);  // unplugged: the node is gone, the line never hangs up
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 0.0; }));
  const auto logs = host.logs();
  EXPECT_TRUE(std::any_of(logs.begin(), logs.end(), [](const std::string& l) {
    return l.find("lost") != std::string::npos && l.find("reopening") != std::string::npos;
  }));

  pty_pair second;
  point_link(link, second.slave_name);
  ASSERT_TRUE(
      host.wait_for([&] { return host.counter("connections") == 2 && host.gauge("connected") == 1.0; }));
  second.write(lines(6, 5));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 10; }));
  EXPECT_DOUBLE_EQ(host.samples()[9].t, 10.0);
  ::close(held);
}

// The path moved to a new node while the old one is still open and silent: the new one is read.
TEST(SensorSerial, FollowsThePathToANewDeviceWhileTheOldOneStaysOpen) {
  temp_dir dir;
  const std::filesystem::path link = dir / "ttyMOVED";
  pty_pair first;
  point_link(link, first.slave_name);
  test_host host;
  stage_handle stage(host, "sensor.serial", {{"device", link.string()}, {"reopen_s", 0.02}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));

  pty_pair second;
  point_link(link, second.slave_name);  // first stays open: no hang-up on the old line
  ASSERT_TRUE(host.wait_for([&] { return host.counter("connections") == 2; }));
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));
  second.write(lines(1, 5));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 5; }));
}

TEST(SensorSerial, MissingDeviceAtStartIsRetriedNotFatal) {
  temp_dir dir;
  const std::filesystem::path link = dir / "ttyLATER";
  test_host host;
  stage_handle stage(host, "sensor.serial", {{"device", link.string()}, {"reopen_s", 0.02}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  EXPECT_EQ(host.gauge("connected"), 0.0);
  pty_pair board;
  point_link(link, board.slave_name);
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));
  board.write(lines(1, 5));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 5; }));
}

}  // namespace
}  // namespace marionette::sensor
