// The scripted trajectories (ground-truth consistency), the synthetic sensor, and
// run_simulate() into a real sensor.tcp / sensor.udp stage.
#include "sensor/simulate.hpp"
#include "sensor/calibration_trajectory.hpp"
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
  EXPECT_EQ(err.str(),
            "simulate: unknown script \"dance\" (expected punch, kick, circle, idle, still, turn, tumble or "
            "six-pose)\n");
  err.str("");
  o.script = "punch";
  o.format = "xml";
  EXPECT_EQ(run_simulate(o, out, err), 2);
  EXPECT_EQ(err.str(), "simulate: unknown format \"xml\" (expected csv, json or binary)\n");
  err.str("");
  o.format = "csv";
  o.speed = 0;
  EXPECT_EQ(run_simulate(o, out, err), 2);
  EXPECT_EQ(err.str(), "simulate: --speed must be a number > 0 (1 = real time)\n");
}

class SensorCalibrationTrajectory : public ::testing::TestWithParam<std::string> {};

// As for the gestures: the gyro integrates to the scripted orientation, and one cycle ends where
// it starts (so --loop plays on without a jump).
TEST_P(SensorCalibrationTrajectory, IntegratedGyroReproducesOrientation) {
  const calibration_trajectory trajectory(GetParam());
  synthetic_imu imu(exact_sensor());
  const double dt = 5e-4;
  Eigen::Quaterniond q = trajectory.at(0.0).q;
  double worst = 0.0;
  for (double t = 0.0; t < trajectory.duration(); t += dt) {
    const mar_imu_sample s = imu.read(trajectory.at(t + dt / 2), t, 0);
    const Eigen::Vector3d w(s.gyro[0], s.gyro[1], s.gyro[2]);
    if (w.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    q.normalize();
    worst = std::max(worst, angle_between(q, trajectory.at(t + dt).q));
  }
  EXPECT_LT(worst, 1e-5) << GetParam();
  EXPECT_LT(angle_between(trajectory.at(0.0).q, trajectory.at(trajectory.duration() - 1e-9).q), 1e-6);
  EXPECT_LT(trajectory.at(trajectory.duration() - 1e-9).angular_velocity.norm(), 1e-6);
}

// The hand turns in place: the accelerometer reads gravity alone, rotated into the sensor.
TEST_P(SensorCalibrationTrajectory, AccelIsGravityAlone) {
  const calibration_trajectory trajectory(GetParam());
  synthetic_imu_settings settings = exact_sensor();
  synthetic_imu imu(settings);
  for (double t = 0.0; t < trajectory.duration(); t += 0.05) {
    const motion_state now = trajectory.at(t);
    EXPECT_EQ(now.acceleration.norm(), 0.0);
    const mar_imu_sample s = imu.read(now, t, 0);
    const Eigen::Vector3d f(s.accel[0], s.accel[1], s.accel[2]);
    ASSERT_LT((now.q * f - Eigen::Vector3d(0, 0, settings.gravity)).norm(), 1e-9) << t;
  }
}

INSTANTIATE_TEST_SUITE_P(Scripts, SensorCalibrationTrajectory,
                         ::testing::Values("still", "turn", "tumble", "six-pose"), [](const auto& info) {
                           return info.param == "six-pose" ? std::string("six_pose") : info.param;
                         });

TEST(SensorCalibrationTrajectory, TurnIsOneLevelTurnWithStillEnds) {
  const calibration_trajectory turn("turn");
  EXPECT_DOUBLE_EQ(turn.duration(), 32.0);
  EXPECT_EQ(turn.at(0.5).angular_velocity.norm(), 0.0);
  EXPECT_EQ(turn.at(31.5).angular_velocity.norm(), 0.0);
  double angle = 0.0, fastest = 0.0;
  for (double t = 0.0; t < turn.duration(); t += 0.001) {
    const Eigen::Vector3d w = turn.at(t + 0.0005).angular_velocity;
    // Level: the sensor's z stays up and the rate is about it.
    ASSERT_LT((turn.at(t).q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
    ASSERT_LT(std::hypot(w.x(), w.y()), 1e-12);
    angle += w.z() * 0.001;
    fastest = std::max(fastest, w.z());
  }
  EXPECT_NEAR(angle, 2 * 3.14159265358979, 1e-6);
  EXPECT_LT(fastest, 15.0 * 3.14159265358979 / 180.0);  // slow: under 15 deg/s
}

TEST(SensorCalibrationTrajectory, SixPoseHoldsEachAxisUpAndDown) {
  const calibration_trajectory six("six-pose");
  synthetic_imu_settings settings = exact_sensor();
  synthetic_imu imu(settings);
  std::vector<int> held;
  for (double t = 0.0; t < six.duration(); t += 0.1) {
    const int pose = six.pose_at(t);
    if (pose < 0) continue;
    if (held.empty() || held.back() != pose) held.push_back(pose);
    const mar_imu_sample s = imu.read(six.at(t), t, 0);
    EXPECT_EQ(six.at(t).angular_velocity.norm(), 0.0);
    // The axis up reads nearly +g (or -g for a "down" pose), within the hand's few degrees.
    const int axis = pose / 2;
    const double sign = pose % 2 == 0 ? 1.0 : -1.0;
    EXPECT_GT(sign * s.accel[axis], settings.gravity * std::cos(5.0 * 3.14159265358979 / 180.0)) << t;
    EXPECT_LT(sign * s.accel[axis], settings.gravity * std::cos(1.5 * 3.14159265358979 / 180.0)) << t;
  }
  EXPECT_EQ(held, (std::vector<int>{4, 0, 5, 1, 2, 3}));  // +z +x -z -x +y -y
  EXPECT_EQ(calibration_trajectory("still").pose_at(1.0), -1);
}

// The distortions: raw = D B + offset for the field, diag(scale) f + offset for the accelerometer.
TEST(SensorSyntheticImu, DistortionsFollowTheModel) {
  synthetic_imu_settings settings = exact_sensor();
  settings.mag_offset = {10, -20, 30};
  settings.mag_matrix << 1.1, 0.1, 0, 0.1, 0.9, 0, 0, 0, 1.0;
  settings.accel_bias = {0.1, 0.2, 0.3};
  settings.accel_scale = {1.01, 0.99, 1.02};
  synthetic_imu imu(settings);
  const calibration_trajectory tumble("tumble");
  for (double t = 0.0; t < tumble.duration(); t += 1.0) {
    const motion_state now = tumble.at(t);
    const mar_imu_sample s = imu.read(now, t, 0);
    const Eigen::Matrix3d to_body = now.q.toRotationMatrix().transpose();
    const Eigen::Vector3d mag = settings.mag_matrix * (to_body * settings.earth_field) + settings.mag_offset;
    const Eigen::Vector3d accel =
        settings.accel_scale.cwiseProduct(to_body * Eigen::Vector3d(0, 0, settings.gravity)) +
        settings.accel_bias;
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(s.mag[i], mag[i], 1e-9);
      EXPECT_NEAR(s.accel[i], accel[i], 1e-9);
    }
  }
}

TEST(SensorSimulate, DistortionOptionsParse) {
  simulate_options o;
  const synthetic_imu_settings defaults;
  synthetic_imu_settings s = simulated_sensor(o);  // nothing given: the defaults
  EXPECT_EQ(s.gyro_bias, defaults.gyro_bias);
  EXPECT_EQ(s.accel_bias, defaults.accel_bias);
  EXPECT_EQ(s.mag_matrix, Eigen::Matrix3d::Identity());
  o.mag_offset = "12,-18.5, 20";
  o.mag_matrix = "1.1,0.05,0, 0.05,0.9,0, 0,0,+1e0";
  o.accel_offset = "0.25,-0.18,0.3";
  o.accel_scale = "1.02,0.985,1.01";
  o.gyro_bias = "0.01,-0.0075,6e-3";
  s = simulated_sensor(o);
  EXPECT_EQ(s.mag_offset, Eigen::Vector3d(12, -18.5, 20));
  Eigen::Matrix3d d;
  d << 1.1, 0.05, 0, 0.05, 0.9, 0, 0, 0, 1;
  EXPECT_EQ(s.mag_matrix, d);
  EXPECT_EQ(s.accel_bias, Eigen::Vector3d(0.25, -0.18, 0.3));
  EXPECT_EQ(s.accel_scale, Eigen::Vector3d(1.02, 0.985, 1.01));
  EXPECT_EQ(s.gyro_bias, Eigen::Vector3d(0.01, -0.0075, 0.006));
}

TEST(SensorSimulate, MalformedDistortionListsAreRefusedNamingTheOption) {
  const auto refusal = [](void (*set)(simulate_options&)) {
    simulate_options o;
    o.connect = "127.0.0.1:9";
    o.script = "tumble";
    set(o);
    std::ostringstream out, err;
    EXPECT_EQ(run_simulate(o, out, err), 2);
    EXPECT_EQ(out.str(), "");
    return err.str();
  };
  EXPECT_EQ(refusal([](simulate_options& o) { o.mag_offset = "1,2"; }),
            "simulate: --mag-offset: expected 3 comma-separated numbers X,Y,Z, got \"1,2\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.mag_matrix = "1,0,0,0,1,0,0,0"; }),
            "simulate: --mag-matrix: expected 9 comma-separated numbers a,b,c,d,e,f,g,h,i (row-major), got "
            "\"1,0,0,0,1,0,0,0\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.mag_matrix = "1,0,0,0,1,0,0,0,0"; }),
            "simulate: --mag-matrix: the matrix must be invertible, got \"1,0,0,0,1,0,0,0,0\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.accel_offset = "0.1,x,0"; }),
            "simulate: --accel-offset: expected 3 comma-separated numbers X,Y,Z, got \"0.1,x,0\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.accel_scale = "1,0,1"; }),
            "simulate: --accel-scale: every scale must be > 0, got \"1,0,1\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.gyro_bias = "0.01,,0"; }),
            "simulate: --gyro-bias: expected 3 comma-separated numbers X,Y,Z, got \"0.01,,0\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.gyro_bias = "0.01,0,0,"; }),
            "simulate: --gyro-bias: expected 3 comma-separated numbers X,Y,Z, got \"0.01,0,0,\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) { o.gyro_bias = "0.01,0,nan"; }),
            "simulate: --gyro-bias: expected 3 comma-separated numbers X,Y,Z, got \"0.01,0,nan\"\n");
  EXPECT_EQ(refusal([](simulate_options& o) {
              o.script.clear();
              o.replay = "rec.csv";
              o.mag_offset = "1,2,3";
            }),
            "simulate: --mag-offset applies to a --script, not to a --replay\n");
}

// A distorted tumble over UDP arrives as the synthetic sensor reads it.
TEST(SensorSimulate, DistortedScriptIntoUdpStage) {
  test_host host;
  stage_handle stage(host, "sensor.udp", {{"listen", "127.0.0.1:0"}, {"format", "json"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  simulate_options o;
  o.udp = "127.0.0.1:" + std::to_string(stage.object<udp_source>().local_port());
  o.format = "json";
  o.script = "still";
  o.rate = 1000;
  o.duration = 0.05;
  o.mag_offset = "100,-200,300";
  std::ostringstream out, err;
  ASSERT_EQ(run_simulate(o, out, err), 0) << err.str();
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 50; }));
  const synthetic_imu_settings settings = simulated_sensor(o);
  const Eigen::Vector3d expected =
      calibration_trajectory("still").at(0).q.conjugate() * settings.earth_field + settings.mag_offset;
  for (const auto& s : host.samples())
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.mag[i], expected[i], 5 * settings.mag_noise);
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
