// sample_checker's clock: time order, and taking up the clock again after a jump.
#include "sensor/sample_checker.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace marionette::sensor {
namespace {

struct collected final : sample_receiver {
  std::vector<double> times;
  std::map<std::string, unsigned> drops;
  unsigned resyncs = 0;
  void on_sample(const mar_imu_sample& s) override { times.push_back(s.t); }
  void on_drop(drop_reason r) override { ++drops[to_string(r)]; }
  void on_sequence_gap(uint64_t) override {}
  void on_resync() override { ++resyncs; }
};

void feed(sample_checker& checker, collected& out, std::initializer_list<double> times) {
  for (double t : times) {
    raw_sample raw;
    raw.imu.t = t;
    raw.imu.accel[2] = 9.8;
    raw.imu.mag[0] = raw.imu.mag[1] = raw.imu.mag[2] = NAN;
    raw.imu.temperature = NAN;
    raw.has_time = true;
    checker.check(raw, 0.0, out);
  }
}

TEST(SensorClock, OneSampleFromTheFarFutureCostsTwoSamplesNotTheSource) {
  sample_checker checker;
  collected out;
  feed(checker, out, {1.00, 1.01, 1e15, 1.02, 1.03, 1.04, 1.05, 1.06});
  // 1e15 passed (it was in order); 1.02 and 1.03 were dropped, 1.04 completed a run of three
  // that agree, and the clock goes on from there.
  EXPECT_EQ(out.times, (std::vector<double>{1.00, 1.01, 1e15, 1.04, 1.05, 1.06}));
  EXPECT_EQ(out.drops["time_backwards"], 2u);
  EXPECT_EQ(out.resyncs, 1u);
}

TEST(SensorClock, ScatteredLateSamplesNeverResync) {
  sample_checker checker;
  collected out;
  // Each late sample is older than the last accepted one, and the late ones do not agree with
  // each other (out of order, or seconds apart): a reordering network, not a new clock.
  feed(checker, out, {10.0, 10.1, 9.5, 10.2, 9.0, 8.0, 10.3, 5.0, 7.0, 9.9, 10.4});
  EXPECT_EQ(out.times, (std::vector<double>{10.0, 10.1, 10.2, 10.3, 10.4}));
  EXPECT_EQ(out.drops["time_backwards"], 6u);
  EXPECT_EQ(out.resyncs, 0u);
}

TEST(SensorClock, EqualTimesPassAndAnInOrderSampleEndsARun) {
  sample_checker checker;
  collected out;
  feed(checker, out, {5.0, 5.0, 4.0, 4.01, 5.1, 4.02, 4.03, 5.2});
  EXPECT_EQ(out.times, (std::vector<double>{5.0, 5.0, 5.1, 5.2}));
  EXPECT_EQ(out.resyncs, 0u);
}

}  // namespace
}  // namespace marionette::sensor
