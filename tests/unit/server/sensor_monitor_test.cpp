// The sensor set-up checks: streams from the synthetic sensor, correct and with each fault a
// user can make (units, signs, swapped axes, a missing or mis-scaled magnetometer, an unsteady
// link), and the promise that memory stays fixed however long the stream runs.
#include "sensor_check/sensor_monitor.hpp"
#include "sensor/gesture_trajectory.hpp"
#include "sensor/synthetic_imu.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <utility>
#include <vector>

// Every heap allocation of the test program, to show that add() makes none. Not inlined, so the
// compiler does not pair a caller's `new` with the free() inside.
namespace {
std::atomic<std::size_t> heap_allocations{0};
}
[[gnu::noinline]] void* operator new(std::size_t n) {
  ++heap_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace marionette::sensor_check {
namespace {

using nlohmann::json;
using sensor::motion_state;
using sensor::synthetic_imu;
using sensor::synthetic_imu_settings;
using stream = std::vector<mar_imu_sample>;

#if defined(__SANITIZE_ADDRESS__)
constexpr bool sanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool sanitized = true;
#else
constexpr bool sanitized = false;
#endif
#else
constexpr bool sanitized = false;
#endif

constexpr double pi = 3.14159265358979323846;
constexpr double host_offset = 1000.0;  // host clock = sensor clock + this

// A hand turning on the spot: still, then turning smoothly about all three axes at once (each at
// its own frequency, so every axis and many orientations are seen), then still again. The
// orientation is the integral of the rate, so gyro, accelerometer and magnetometer agree.
struct turning {
  synthetic_imu_settings sensor;  // noise and bias of the synthetic sensor
  double rate_hz = 100.0;
  double still_before_s = 3.0, turning_s = 12.0, still_after_s = 3.0;
  double amplitude = 0.8;  // rad/s on each axis
  double jitter = 0.0;     // each interval is the period times 1 + jitter * U(-1, 1)
  uint32_t seed = 1;
};

Eigen::Vector3d turning_rate(const turning& spec, double t) {
  const double tau = t - spec.still_before_s;
  if (tau <= 0 || tau >= spec.turning_s) return Eigen::Vector3d::Zero();
  const double edge = std::min({tau, spec.turning_s - tau, 1.0});
  const double envelope = std::pow(std::sin(0.5 * pi * edge), 2);
  return spec.amplitude * envelope *
         Eigen::Vector3d(std::sin(2 * pi * 0.21 * tau), std::sin(2 * pi * 0.33 * tau + 1.0),
                         std::sin(2 * pi * 0.27 * tau + 2.0));
}

stream turning_stream(const turning& spec = {}) {
  synthetic_imu_settings settings = spec.sensor;
  settings.seed = spec.seed;
  synthetic_imu imu(settings);
  std::mt19937 rng(spec.seed + 1000);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  const double end = spec.still_before_s + spec.turning_s + spec.still_after_s;
  stream out;
  uint64_t seq = 0;
  for (double t = 0; t < end;) {
    motion_state state;
    state.q = q;
    state.angular_velocity = turning_rate(spec, t);
    mar_imu_sample s = imu.read(state, t, seq++);
    s.host_t = t + host_offset;
    out.push_back(s);
    const double dt = (1.0 + spec.jitter * unit(rng)) / spec.rate_hz;
    // The rate at the middle of the interval, applied as an exact rotation in the body frame.
    const Eigen::Vector3d w = turning_rate(spec, t + 0.5 * dt);
    if (w.norm() > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * dt, w.normalized()));
    q.normalize();
    t += dt;
  }
  return out;
}

stream transformed(stream samples, const std::function<void(mar_imu_sample&)>& fault) {
  for (mar_imu_sample& s : samples) fault(s);
  return samples;
}

json run(const stream& samples, sensor_monitor& monitor) {
  for (const mar_imu_sample& s : samples) monitor.add(s);
  return monitor.report(samples.empty() ? host_offset : samples.back().host_t + 0.01);
}

json run(const stream& samples) {
  sensor_monitor monitor;
  return run(samples, monitor);
}

json find_check(const json& report, const std::string& id) {
  for (const json& c : report.at("checks"))
    if (c.at("id") == id) return c;
  ADD_FAILURE() << "no check " << id;
  return json::object();
}

std::string status(const json& report, const std::string& id) {
  return find_check(report, id).value("status", "");
}

std::string message(const json& report, const std::string& id) {
  return find_check(report, id).value("message", "");
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

const std::vector<std::string> check_ids{"samples", "rate", "accel_units", "gyro_units",
                                         "axes",    "mag",  "temperature"};

TEST(SensorMonitor, EmptyMonitorFailsSamplesAndKnowsNothingElse) {
  sensor_monitor monitor;
  const json r = monitor.report(5.0);
  EXPECT_EQ(r.at("samples"), 0);
  EXPECT_TRUE(r.at("rate").at("hz").is_null());
  EXPECT_TRUE(r.at("norms").at("mag_ut").is_null());
  EXPECT_EQ(r.at("at_rest"), false);
  ASSERT_EQ(r.at("checks").size(), check_ids.size());
  for (std::size_t i = 0; i < check_ids.size(); ++i) {
    const json& c = r.at("checks")[i];
    EXPECT_EQ(c.at("id"), check_ids[i]);
    EXPECT_EQ(c.at("status"), i == 0 ? "fail" : "unknown") << c;
    EXPECT_FALSE(c.at("message").get<std::string>().empty());
    EXPECT_TRUE(c.at("fix").is_string());
  }
  EXPECT_EQ(message(r, "samples"), "no samples yet");
}

// Before there is evidence, each check says what the user should do to let it decide.
TEST(SensorMonitor, ChecksStayUnknownUntilThereIsEvidence) {
  turning spec;
  spec.still_before_s = 0.5;
  spec.turning_s = spec.still_after_s = 0.0;
  json r = run(turning_stream(spec));
  EXPECT_EQ(status(r, "samples"), "ok");
  EXPECT_EQ(status(r, "rate"), "unknown");
  EXPECT_EQ(message(r, "rate"), "measuring the rate: keep the sensor streaming for 1 s");
  EXPECT_EQ(status(r, "accel_units"), "unknown");
  EXPECT_EQ(message(r, "accel_units"), "hold the sensor still for 2 s");
  EXPECT_EQ(status(r, "mag"), "unknown");

  // Still for long: what needs rest is decided, what needs motion is not.
  spec.still_before_s = 4.0;
  r = run(turning_stream(spec));
  EXPECT_EQ(r.at("at_rest"), true);
  EXPECT_GT(r.at("rest_s").get<double>(), 3.0);
  EXPECT_EQ(status(r, "rate"), "ok");
  EXPECT_EQ(status(r, "accel_units"), "ok");
  EXPECT_EQ(status(r, "mag"), "ok");
  EXPECT_EQ(status(r, "gyro_units"), "unknown");
  EXPECT_EQ(message(r, "gyro_units"), "turn the sensor slowly, a quarter turn or more, a few times");
  EXPECT_EQ(status(r, "axes"), "unknown");
  EXPECT_EQ(message(r, "axes"), "turn the sensor slowly about each of its three axes in turn");
  EXPECT_TRUE(r.at("fit").at("gyro_scale_from").is_null());
}

TEST(SensorMonitor, CorrectStreamPassesEveryCheck) {
  const json r = run(turning_stream());
  for (const std::string& id : check_ids) EXPECT_EQ(status(r, id), "ok") << find_check(r, id);
  EXPECT_NEAR(r.at("rate").at("hz").get<double>(), 100.0, 0.5);
  EXPECT_NEAR(r.at("rate").at("host_hz").get<double>(), 100.0, 0.5);
  EXPECT_NEAR(r.at("rate").at("interval_ms").at("p50").get<double>(), 10.0, 0.3);
  EXPECT_EQ(r.at("rate").at("gaps"), 0);
  EXPECT_NEAR(r.at("norms").at("accel_ms2").at("at_rest").get<double>(), 9.81, 0.1);
  EXPECT_NEAR(r.at("norms").at("mag_ut").at("mean").get<double>(), std::hypot(20.0, 42.0), 1.0);
  const double s = r.at("fit").at("gyro_scale");
  EXPECT_NEAR(s, 1.0, 0.03);
  EXPECT_NEAR(r.at("fit").at("axes_det").get<double>(), 1.0, 0.1);
  EXPECT_EQ(r.at("fit").at("gyro_scale_from"), "accelerometer and magnetometer");
  EXPECT_EQ(r.at("at_rest"), true);
}

// A noisier part at a higher rate (an unfiltered MPU-6050 class accelerometer, a coarse
// magnetometer): the same verdicts, as the fits and the stillness test do not depend on the rate.
TEST(SensorMonitor, NoisySensorAt400HzPassesToo) {
  turning spec;
  spec.rate_hz = 400.0;
  spec.sensor.accel_noise = 0.1;
  spec.sensor.gyro_noise = 0.01;
  spec.sensor.mag_noise = 1.0;
  spec.seed = 3;
  const json r = run(turning_stream(spec));
  for (const std::string& id : check_ids) EXPECT_EQ(status(r, id), "ok") << find_check(r, id);
  EXPECT_NEAR(r.at("rate").at("hz").get<double>(), 400.0, 2.0);
  EXPECT_NEAR(r.at("fit").at("gyro_scale").get<double>(), 1.0, 0.03);
}

TEST(SensorMonitor, AccelerometerInGFails) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& a : s.accel) a /= 9.80665;
  }));
  const json c = find_check(r, "accel_units");
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_EQ(c.at("message"), "accelerometer in g, expected m/s^2 (|a| at rest = 1.00)");
  EXPECT_EQ(c.at("fix"), "multiply by 9.80665, or name the columns ax_g,ay_g,az_g in the CSV header");
  // The rotation checks do not care about the accelerometer's unit.
  EXPECT_EQ(status(r, "gyro_units"), "ok");
  EXPECT_EQ(status(r, "axes"), "ok");
}

TEST(SensorMonitor, AccelerometerInMilligOrRawCountsFails) {
  json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& a : s.accel) a *= 1000.0 / 9.80665;
  }));
  EXPECT_EQ(status(r, "accel_units"), "fail");
  EXPECT_TRUE(contains(message(r, "accel_units"), "accelerometer in mg")) << message(r, "accel_units");
  r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& a : s.accel) a *= 16384.0 / 9.80665;
  }));
  EXPECT_EQ(status(r, "accel_units"), "fail");
  EXPECT_TRUE(contains(message(r, "accel_units"), "like 16384 counts per g")) << message(r, "accel_units");
}

TEST(SensorMonitor, GyroInDegreesPerSecondFails) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& w : s.gyro) w *= 57.2958;
  }));
  const json c = find_check(r, "gyro_units");
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_TRUE(contains(c.at("message"), "gyro in deg/s? values 57x too large")) << c;
  EXPECT_TRUE(contains(c.at("fix"), "gx_dps,gy_dps,gz_dps")) << c;
  EXPECT_NEAR(r.at("fit").at("gyro_scale").get<double>() * 57.2958, 1.0, 0.03);
  // The axes agree whatever the unit.
  EXPECT_EQ(status(r, "axes"), "ok");
  // And rest is still found (the gyro's stillness threshold follows its scale).
  EXPECT_EQ(status(r, "accel_units"), "ok");
}

TEST(SensorMonitor, GyroConvertedTwiceFails) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& w : s.gyro) w /= 57.2958;
  }));
  EXPECT_EQ(status(r, "gyro_units"), "fail");
  EXPECT_TRUE(contains(message(r, "gyro_units"), "57x too small")) << find_check(r, "gyro_units");
  EXPECT_NEAR(r.at("fit").at("gyro_scale").get<double>() / 57.2958, 1.0, 0.03);
}

TEST(SensorMonitor, GyroSignInvertedFails) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& w : s.gyro) w = -w;
  }));
  EXPECT_EQ(status(r, "gyro_units"), "fail");
  EXPECT_TRUE(contains(message(r, "gyro_units"), "gyro sign inverted")) << find_check(r, "gyro_units");
  EXPECT_NEAR(r.at("fit").at("gyro_scale").get<double>(), -1.0, 0.03);
  EXPECT_EQ(status(r, "axes"), "fail");
  EXPECT_TRUE(contains(message(r, "axes"), "all three gyro axes inverted")) << find_check(r, "axes");
}

TEST(SensorMonitor, OneGyroAxisInvertedIsLeftHanded) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) { s.gyro[1] = -s.gyro[1]; }));
  const json c = find_check(r, "axes");
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_TRUE(contains(c.at("message"), "axes left-handed: gyro y is inverted")) << c;
  EXPECT_EQ(c.at("fix"), "negate gy: send the gyro as (gx, -gy, gz)");
  EXPECT_NEAR(r.at("fit").at("axes_det").get<double>(), -1.0, 0.1);
  // The unit is still right: the gyro check looks at R's scale, not at its trace.
  EXPECT_EQ(status(r, "gyro_units"), "ok") << find_check(r, "gyro_units");
}

TEST(SensorMonitor, SwappedGyroAxesAreNamed) {
  const json r =
      run(transformed(turning_stream(), [](mar_imu_sample& s) { std::swap(s.gyro[0], s.gyro[1]); }));
  const json c = find_check(r, "axes");
  // A swap of two axes mirrors the frame: left-handed.
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_TRUE(contains(c.at("message"), "gyro x and y swapped against the accelerometer's")) << c;
  EXPECT_EQ(c.at("fix"), "send the gyro as (gy, gx, gz)");
  EXPECT_NEAR(r.at("fit").at("axes_det").get<double>(), -1.0, 0.1);
  EXPECT_EQ(status(r, "gyro_units"), "ok") << find_check(r, "gyro_units");
}

TEST(SensorMonitor, RotatedGyroAxesWarn) {
  // The gyro mounted a quarter turn about z from the accelerometer: a proper rotation.
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    const double x = s.gyro[0];
    s.gyro[0] = s.gyro[1];
    s.gyro[1] = -x;
  }));
  const json c = find_check(r, "axes");
  EXPECT_EQ(c.at("status"), "warn");
  EXPECT_TRUE(contains(c.at("message"), "gyro axes swapped against the accelerometer's")) << c;
  EXPECT_EQ(c.at("fix"), "send the gyro as (-gy, gx, gz)");
}

TEST(SensorMonitor, OneAccelerometerAxisInvertedWarns) {
  // A mirrored accelerometer looks like a gyro turned half a turn about that axis.
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) { s.accel[1] = -s.accel[1]; }));
  const json c = find_check(r, "axes");
  EXPECT_EQ(c.at("status"), "warn");
  EXPECT_TRUE(contains(c.at("message"), "or the accelerometer's y is")) << c;
  EXPECT_TRUE(contains(c.at("fix"), "negate ay")) << c;
}

TEST(SensorMonitor, MagnetometerInGaussFails) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    for (double& m : s.mag) m *= 0.01;
  }));
  const json c = find_check(r, "mag");
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_TRUE(contains(c.at("message"), "magnetometer in gauss? expected uT (|m| = 0.46")) << c;
  EXPECT_EQ(c.at("fix"), "multiply by 100, or name the columns mx_gauss,my_gauss,mz_gauss in the CSV header");
}

TEST(SensorMonitor, MissingMagnetometerWarnsAndTheRestStillDecides) {
  for (const double value : {std::numeric_limits<double>::quiet_NaN(), 0.0}) {
    const json r = run(transformed(turning_stream(), [value](mar_imu_sample& s) {
      for (double& m : s.mag) m = value;
      s.flags &= ~MAR_IMU_HAS_MAG;
    }));
    const json c = find_check(r, "mag");
    EXPECT_EQ(c.at("status"), "warn");
    EXPECT_TRUE(contains(c.at("message"), "heading will drift; fusion uses gyro and accelerometer only"))
        << c;
    EXPECT_EQ(c.at("fix"), "connect the magnetometer, or set the fusion stage's use_mag to false");
    EXPECT_TRUE(r.at("norms").at("mag_ut").is_null());
    // Gravity alone, seen from many orientations, fixes the gyro's scale and axes.
    EXPECT_EQ(status(r, "gyro_units"), "ok") << find_check(r, "gyro_units");
    EXPECT_EQ(status(r, "axes"), "ok") << find_check(r, "axes");
    EXPECT_EQ(r.at("fit").at("gyro_scale_from"), "accelerometer");
  }
  // A placeholder value that never changes is no magnetometer either.
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    s.mag[0] = 12.0;
    s.mag[1] = s.mag[2] = 0.0;
  }));
  EXPECT_EQ(message(r, "mag"),
            "magnetometer absent (constant): heading will drift; fusion uses gyro and accelerometer only");
}

TEST(SensorMonitor, MagnetometerAxesOfItsOwnAreNamed) {
  // The MPU-9250's AK8963: x and y swapped, z inverted against the accelerometer.
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    const double x = s.mag[0];
    s.mag[0] = s.mag[1];
    s.mag[1] = x;
    s.mag[2] = -s.mag[2];
  }));
  const json c = find_check(r, "mag");
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_TRUE(contains(c.at("message"), "magnetometer axes differ from the accelerometer's")) << c;
  EXPECT_EQ(c.at("fix"), "send the magnetometer as (my, mx, -mz)");
  // The gyro agrees with the accelerometer, which stays the reference.
  EXPECT_EQ(status(r, "gyro_units"), "ok") << find_check(r, "gyro_units");
  EXPECT_EQ(status(r, "axes"), "ok") << find_check(r, "axes");
}

TEST(SensorMonitor, UncalibratedMagnetometerWarns) {
  synthetic_imu_settings settings;
  const Eigen::Vector3d hard_iron(35.0, -20.0, 10.0);  // uT, a board's own field
  const json r = run(transformed(turning_stream(), [&](mar_imu_sample& s) {
    for (int i = 0; i < 3; ++i) s.mag[i] += hard_iron[i];
  }));
  EXPECT_EQ(status(r, "mag"), "warn");
  EXPECT_TRUE(contains(message(r, "mag"), "field distorted or not calibrated")) << find_check(r, "mag");
  EXPECT_EQ(find_check(r, "mag").at("fix"), "run the magnetometer calibration, away from metal and magnets");
}

TEST(SensorMonitor, GyroBiasAtRestWarns) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) {
    s.gyro[0] += 0.08;
    s.gyro[2] -= 0.05;
  }));
  const json c = find_check(r, "gyro_units");
  EXPECT_EQ(c.at("status"), "warn");
  EXPECT_TRUE(contains(c.at("message"), "gyro in rad/s, but it reads 0.10")) << c;
  EXPECT_TRUE(contains(c.at("fix"), "calibrate the gyro bias")) << c;
  // The fit carries the bias as its own unknown: the axes stay right.
  EXPECT_EQ(status(r, "axes"), "ok") << find_check(r, "axes");
}

TEST(SensorMonitor, IrregularIntervalsWarn) {
  turning spec;
  spec.jitter = 0.6;  // intervals 4..16 ms
  const json r = run(turning_stream(spec));
  const json c = find_check(r, "rate");
  EXPECT_EQ(c.at("status"), "warn");
  EXPECT_TRUE(contains(c.at("message"), "rate unstable")) << c;
  EXPECT_GT(r.at("rate").at("jitter").get<double>(), 0.25);
  EXPECT_LT(r.at("rate").at("jitter").get<double>(), 0.45);
  // The rotation fits use the real intervals: they do not mind.
  EXPECT_EQ(status(r, "gyro_units"), "ok");
  EXPECT_EQ(status(r, "axes"), "ok");
}

TEST(SensorMonitor, DroppedSamplesAreCountedAsGaps) {
  stream kept;
  const stream all = turning_stream();
  for (std::size_t i = 0; i < all.size(); ++i)
    if (i % 20 >= 3) kept.push_back(all[i]);  // three in twenty lost together: a 40 ms interval
  const json r = run(kept);
  const json c = find_check(r, "rate");
  EXPECT_EQ(c.at("status"), "warn");
  EXPECT_TRUE(
      contains(c.at("message"), "interval jitter 0.00 (CV), 5.8 % of intervals are gaps over 25.0 ms"))
      << c;
  EXPECT_EQ(r.at("rate").at("gaps"), (all.size() - 1) / 20);
  EXPECT_NEAR(r.at("rate").at("interval_ms").at("max").get<double>(), 40.0, 0.5);
}

TEST(SensorMonitor, StaleStreamFails) {
  sensor_monitor monitor;
  const stream samples = turning_stream();
  for (const mar_imu_sample& s : samples) monitor.add(s);
  const json r = monitor.report(samples.back().host_t + 5.0);
  EXPECT_EQ(status(r, "samples"), "fail");
  EXPECT_EQ(message(r, "samples"), "stream stale: no sample for 5.0 s");
  EXPECT_NEAR(r.at("rate").at("stale_s").get<double>(), 5.0, 1e-9);
  EXPECT_EQ(status(monitor.report(samples.back().host_t + 1.0), "samples"), "ok");
}

TEST(SensorMonitor, TimeInMillisecondsFails) {
  const json r = run(transformed(turning_stream(), [](mar_imu_sample& s) { s.t *= 1000.0; }));
  const json c = find_check(r, "rate");
  EXPECT_EQ(c.at("status"), "fail");
  EXPECT_TRUE(contains(c.at("message"), "sensor time in milliseconds?")) << c;
  EXPECT_EQ(c.at("fix"), "send t in seconds, or name the column t_ms in the CSV header");
}

// A replay that loops starts its time again: no interval, no gap across the restart.
TEST(SensorMonitor, DiscontinuityIsNoGap) {
  turning spec;
  spec.turning_s = 0;
  const stream pass = turning_stream(spec);
  sensor_monitor monitor;
  for (int loop = 0; loop < 3; ++loop) {
    for (std::size_t i = 0; i < pass.size(); ++i) {
      mar_imu_sample s = pass[i];
      s.host_t += loop * 10.0;
      if (i == 0 && loop > 0) s.flags |= MAR_IMU_DISCONTINUITY;
      monitor.add(s);
    }
  }
  const json r = monitor.report(pass.back().host_t + 20.0);
  EXPECT_EQ(r.at("rate").at("gaps"), 0);
  EXPECT_NEAR(r.at("rate").at("interval_ms").at("max").get<double>(), 10.0, 0.1);
  EXPECT_NEAR(r.at("rate").at("hz").get<double>(), 100.0, 0.5);
  EXPECT_EQ(status(r, "rate"), "ok");
}

// The scripted gestures (fast, with linear acceleration, about two body axes only) never make a
// check fail on a correct sensor.
TEST(SensorMonitor, ScriptedGesturesRaiseNoFalseAlarm) {
  synthetic_imu imu;
  stream samples;
  double t = 0;
  uint64_t seq = 0;
  for (const char* name : {"idle", "idle", "punch", "kick", "circle", "punch", "kick", "circle", "idle"}) {
    const sensor::gesture_trajectory script(name);
    for (double local = 0; local < script.duration(); local += 0.01, t += 0.01) {
      mar_imu_sample s = imu.read(script.at(local), t, seq++);
      s.host_t = t + host_offset;
      samples.push_back(s);
    }
  }
  const json r = run(samples);
  for (const std::string& id : check_ids) EXPECT_NE(status(r, id), "fail") << find_check(r, id);
  EXPECT_EQ(status(r, "accel_units"), "ok");
  EXPECT_NE(status(r, "gyro_units"), "warn") << find_check(r, "gyro_units");
}

TEST(SensorMonitor, ResetForgetsEverything) {
  sensor_monitor monitor;
  run(turning_stream(), monitor);
  monitor.reset();
  EXPECT_EQ(monitor.samples(), 0u);
  EXPECT_EQ(monitor.report(5.0), sensor_monitor().report(5.0));
}

// add() allocates nothing and the object holds all the state (its size is the bound): after a
// million samples nothing was allocated, and the report still describes the recent stream.
TEST(SensorMonitor, MemoryStaysFixedOverAMillionSamples) {
  const stream base = turning_stream();
  const double span = base.back().t + 0.01;
  auto monitor = std::make_unique<sensor_monitor>();
  static_assert(sensor_monitor::footprint_bytes() == sizeof(sensor_monitor));
  EXPECT_LT(sensor_monitor::footprint_bytes(), 16384u);
  const std::size_t before = heap_allocations.load();
  // A million samples take 0.2 s optimised; the sanitizer build, twenty times slower, runs 1e5.
  const std::size_t n = sanitized ? 100000 : 1000000;
  double last_host_t = 0;
  for (std::size_t i = 0; i < n; ++i) {
    mar_imu_sample s = base[i % base.size()];
    const double shift = double(i / base.size()) * span;
    s.t += shift;
    s.host_t += shift;
    // Each pass starts from the first orientation again: a new stream, as a looping replay says.
    if (i > 0 && i % base.size() == 0) s.flags |= MAR_IMU_DISCONTINUITY;
    last_host_t = s.host_t;
    monitor->add(s);
  }
  EXPECT_EQ(heap_allocations.load(), before);
  EXPECT_EQ(monitor->samples(), n);
  const json r = monitor->report(last_host_t + 0.01);
  EXPECT_EQ(r.at("samples"), n);
  EXPECT_NEAR(r.at("rate").at("hz").get<double>(), 100.0, 0.5);
  for (const std::string& id : check_ids) EXPECT_EQ(status(r, id), "ok") << find_check(r, id);
}

}  // namespace
}  // namespace marionette::sensor_check
