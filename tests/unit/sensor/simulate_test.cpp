// The scripted trajectories (ground-truth consistency), the synthetic sensor, and
// run_simulate() into a real sensor.tcp / sensor.udp stage.
#include "sensor/simulate.hpp"
#include "sensor/gesture_trajectory.hpp"
#include "sensor/synthetic_imu.hpp"
#include "sensor/tcp_source.hpp"
#include "sensor/udp_source.hpp"
#include "temp_dir.hpp"
#include "test_host.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace marionette::sensor {
namespace {

using testing::stage_handle;
using testing::temp_dir;
using testing::test_host;

double angle_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return 2.0 * std::acos(std::min(1.0, std::fabs(a.normalized().dot(b.normalized()))));
}

synthetic_imu_settings exact_sensor() {
  synthetic_imu_settings s;
  s.gyro_noise = s.accel_noise = s.mag_noise = 0.0;
  s.gyro_bias.setZero();
  s.accel_bias.setZero();
  return s;
}

class SensorTrajectory : public ::testing::TestWithParam<std::string> {};

// Integrating the synthetic gyro (exact sensor) from the first orientation reproduces the
// scripted orientation through the whole cycle.
TEST_P(SensorTrajectory, IntegratedGyroReproducesOrientation) {
  const gesture_trajectory trajectory(GetParam());
  synthetic_imu imu(exact_sensor());
  const double dt = 1e-4;
  Eigen::Quaterniond q = trajectory.at(0.0).q;
  double worst = 0.0;
  for (double t = 0.0; t < trajectory.duration(); t += dt) {
    // Midpoint rule: the rate at t + dt/2, applied as an exact rotation in the body frame.
    const mar_imu_sample s = imu.read(trajectory.at(t + dt / 2), t, 0);
    const Eigen::Vector3d w(s.gyro[0], s.gyro[1], s.gyro[2]);
    if (w.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    q.normalize();
    worst = std::max(worst, angle_between(q, trajectory.at(t + dt).q));
  }
  EXPECT_LT(worst, 1e-5) << GetParam();
}

// The accelerometer minus gravity, rotated to earth, is the second derivative of position.
TEST_P(SensorTrajectory, AccelMinusGravityIsSecondDerivativeOfPosition) {
  const gesture_trajectory trajectory(GetParam());
  synthetic_imu_settings settings = exact_sensor();
  synthetic_imu imu(settings);
  const double h = 1e-4;
  double worst = 0.0, peak = 0.0;
  for (double t = h; t < trajectory.duration() - h; t += 0.005) {
    const motion_state now = trajectory.at(t);
    const mar_imu_sample s = imu.read(now, t, 0);
    const Eigen::Vector3d f(s.accel[0], s.accel[1], s.accel[2]);
    const Eigen::Vector3d a_earth = now.q * f - Eigen::Vector3d(0, 0, settings.gravity);
    const Eigen::Vector3d numeric =
        (trajectory.at(t + h).position - 2.0 * now.position + trajectory.at(t - h).position) / (h * h);
    worst = std::max(worst, (a_earth - numeric).norm());
    peak = std::max(peak, numeric.norm());
    // The magnetometer rotated back to earth is the earth's field.
    const Eigen::Vector3d m(s.mag[0], s.mag[1], s.mag[2]);
    ASSERT_LT((now.q * m - settings.earth_field).norm(), 1e-9);
  }
  EXPECT_LT(worst, 1e-3) << GetParam();
  if (GetParam() != "idle") {
    EXPECT_GT(peak, 1.0) << GetParam();  // the gesture really moves
  }
}

TEST_P(SensorTrajectory, ButtonHeldDuringTheGestureOnly) {
  const gesture_trajectory trajectory(GetParam());
  const bool moves = GetParam() != "idle";
  EXPECT_FALSE(trajectory.at(trajectory.gesture_start() - 0.01).button);
  EXPECT_EQ(trajectory.at(trajectory.gesture_start() + 0.01).button, moves);
  EXPECT_EQ(trajectory.at(trajectory.gesture_end() - 0.01).button, moves);
  EXPECT_FALSE(trajectory.at(trajectory.gesture_end() + 0.01).button);
  // At rest before and after: the accelerometer reads gravity only.
  EXPECT_LT(trajectory.at(0.1).acceleration.norm(), 1e-12);
  EXPECT_LT(trajectory.at(trajectory.duration() - 0.1).acceleration.norm(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Scripts, SensorTrajectory, ::testing::Values("punch", "kick", "circle", "idle"));

TEST(SensorSyntheticImu, NoiseAndBiasAreThere) {
  const gesture_trajectory trajectory("idle");
  synthetic_imu_settings settings;
  synthetic_imu imu(settings);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const mar_imu_sample s = imu.read(trajectory.at(0.01 * i), 0.01 * i, i);
    mean += Eigen::Vector3d(s.gyro[0], s.gyro[1], s.gyro[2]) / n;
  }
  EXPECT_NEAR(mean.x(), settings.gyro_bias.x(), 4 * settings.gyro_noise / std::sqrt(n));
  EXPECT_NEAR(mean.y(), settings.gyro_bias.y(), 4 * settings.gyro_noise / std::sqrt(n));
}

TEST(SensorSimulate, BadOptionsExitWithTwo) {
  std::ostringstream out, err;
  simulate_options o;
  o.script = "punch";
  EXPECT_EQ(run_simulate(o, out, err), 2);
  EXPECT_EQ(err.str(), "simulate: give exactly one of --connect HOST:PORT or --udp HOST:PORT\n");
  err.str("");
  o.connect = "127.0.0.1:9";
  o.script = "dance";
  EXPECT_EQ(run_simulate(o, out, err), 2);
  EXPECT_EQ(err.str(), "simulate: unknown script \"dance\" (expected punch, kick, circle or idle)\n");
  err.str("");
  o.script = "punch";
  o.format = "xml";
  EXPECT_EQ(run_simulate(o, out, err), 2);
  EXPECT_EQ(err.str(), "simulate: unknown format \"xml\" (expected csv, json or binary)\n");
}

TEST(SensorSimulate, ConnectionRefusedExitsWithOne) {
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor closed(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  const uint16_t port = closed.local_endpoint().port();
  closed.close();
  std::ostringstream out, err;
  simulate_options o;
  o.connect = "127.0.0.1:" + std::to_string(port);
  o.script = "idle";
  EXPECT_EQ(run_simulate(o, out, err), 1);
  EXPECT_NE(err.str().find("refused"), std::string::npos) << err.str();
}

// A punch over TCP in each format: one cycle arrives whole, in order, with one press and one
// release, and the gyro matches the script within the sensor's noise and bias.
TEST(SensorSimulate, ScriptIntoTcpStage) {
  for (const char* format : {"csv", "json", "binary"}) {
    test_host host;
    stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}, {"format", format}});
    ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
    simulate_options o;
    o.connect = "127.0.0.1:" + std::to_string(stage.object<tcp_source>().local_port());
    o.format = format;
    o.script = "punch";
    o.rate = 400;
    std::ostringstream out, err;
    ASSERT_EQ(run_simulate(o, out, err), 0) << err.str();
    const gesture_trajectory trajectory("punch");
    const auto expected = static_cast<std::size_t>(std::ceil(trajectory.duration() * o.rate));
    EXPECT_EQ(out.str(),
              "sent " + std::to_string(expected) + " samples (" + format + ") to " + o.connect + "\n");
    ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == expected; })) << format;
    const auto samples = host.samples();
    int presses = 0, releases = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      EXPECT_EQ(samples[i].seq, i);
      presses += samples[i].pressed != 0;
      releases += samples[i].released != 0;
      const motion_state truth = trajectory.at(samples[i].t);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(samples[i].gyro[k], truth.angular_velocity[k], 0.03);
      EXPECT_EQ(samples[i].flags, MAR_IMU_HAS_MAG | MAR_IMU_HAS_TEMPERATURE);
    }
    EXPECT_EQ(presses, 1) << format;
    EXPECT_EQ(releases, 1) << format;
    EXPECT_EQ(host.counter("dropped", "malformed"), 0u);
  }
}

TEST(SensorSimulate, ReplayIntoUdpStage) {
  temp_dir dir;
  {
    std::ofstream f(dir / "rec.csv");
    f << "t,gx,gy,gz,ax,ay,az,buttons\n";
    for (int i = 0; i < 25; ++i) f << 10 + i * 0.01 << "," << i * 0.1 << ",0,0,0,0,9.8," << (i > 10) << "\n";
  }
  test_host host;
  stage_handle stage(host, "sensor.udp", {{"listen", "127.0.0.1:0"}, {"format", "json"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  simulate_options o;
  o.udp = "127.0.0.1:" + std::to_string(stage.object<udp_source>().local_port());
  o.format = "json";
  o.replay = (dir / "rec.csv").string();
  std::ostringstream out, err;
  ASSERT_EQ(run_simulate(o, out, err), 0) << err.str();
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 25; }));
  const auto samples = host.samples();
  EXPECT_DOUBLE_EQ(samples[0].t, 10.0);
  EXPECT_DOUBLE_EQ(samples[24].gyro[0], 2.4);
  EXPECT_EQ(samples[11].pressed, 1u);
}

}  // namespace
}  // namespace marionette::sensor
