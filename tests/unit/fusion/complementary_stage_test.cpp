#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "complementary_stage.hpp"
#include "fusion_plugin.hpp"
#include "synthetic_motion.hpp"

namespace mf = marionette::fusion;
using namespace marionette::fusion::testing;

namespace {

// A minimal host: collects emitted motion samples, logs and counters.
struct test_host {
  mar_host host{};
  std::vector<mar_motion_sample> motions;
  std::vector<std::string> logs;
  std::vector<std::string> counted;
  std::string data_dir;

  explicit test_host(std::string dir = "") : data_dir(std::move(dir)) {
    host.struct_size = sizeof(mar_host);
    host.host_data = this;
    host.log = [](const mar_host* h, mar_log_level, const char* m) { self(h).logs.emplace_back(m); };
    host.emit = [](const mar_host* h, const mar_message* m) {
      if (m->type != MAR_MSG_MOTION) return MAR_ERROR;
      self(h).motions.push_back(*m->as.motion);
      return MAR_OK;
    };
    host.now = [](const mar_host*) { return 0.0; };
    host.count = [](const mar_host* h, const char* name, const char* reason, uint64_t delta) {
      // Declarations (delta 0, at creation) are not counts.
      if (delta) self(h).counted.push_back(std::string(name) + "/" + (reason ? reason : ""));
    };
    host.gauge = [](const mar_host*, const char*, double) {};
    host.peer_extension = [](const mar_host*, const char*, mar_stage**) -> const void* { return nullptr; };
    host.data_dir = data_dir.empty() ? nullptr : data_dir.c_str();
    host.stage_id = "fusion";
    host.pipeline_name = "test";
  }
  static test_host& self(const mar_host* h) { return *static_cast<test_host*>(h->host_data); }
};

const mar_stage_factory* factory() {
  const mar_plugin_entry* entry = marionette_fusion_plugin_entry();
  return static_cast<const mar_stage_factory*>(entry->get_factory(MARIONETTE_STAGE_FACTORY_ID));
}

mar_stage* create(test_host& host, const char* params, mar_error* error) {
  return factory()->create(factory(), 0, &host.host, params, error);
}

mar_status send(mar_stage* stage, const mar_imu_sample& s) {
  mar_message m{};
  m.type = MAR_MSG_IMU;
  m.as.imu = &s;
  mar_error e{};
  return stage->process(stage, &m, &e);
}

mar_imu_sample imu_sample(double t, const synthetic_sample& s) {
  mar_imu_sample out{};
  out.t = out.host_t = t;
  for (int i = 0; i < 3; ++i) {
    out.gyro[i] = s.gyro[i];
    out.accel[i] = s.accel[i];
    out.mag[i] = s.mag[i];
  }
  out.temperature = std::nan("");
  out.flags = MAR_IMU_HAS_MAG;
  return out;
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(MARIONETTE_BINARY_DIR) / "test-data" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST(FusionStage, DescriptorAndEntry) {
  const mar_plugin_entry* entry = marionette_fusion_plugin_entry();
  EXPECT_EQ(entry->abi.major, MARIONETTE_ABI_MAJOR);
  ASSERT_EQ(factory()->count(factory()), 1u);
  const mar_stage_descriptor* d = factory()->descriptor(factory(), 0);
  EXPECT_STREQ(d->id, "fusion.complementary");
  EXPECT_EQ(d->kind, MAR_KIND_FUSION);
  EXPECT_EQ(d->accepts, MAR_MASK(MAR_MSG_IMU));
  EXPECT_EQ(d->emits, MAR_MASK(MAR_MSG_MOTION));
  EXPECT_TRUE(nlohmann::json::accept(d->params_schema));
}

TEST(FusionStage, EmitsAFullMotionSamplePerImuSample) {
  test_host host;
  mar_error error{};
  mar_stage* stage = create(host, "{}", &error);
  ASSERT_NE(stage, nullptr) << error.message;
  synthetic_imu imu(21, 0.002, 0.02, 0.2);
  const mf::quat truth = from_euler_deg(10, 20, 30);
  for (int i = 0; i < 500; ++i) ASSERT_EQ(send(stage, imu_sample(0.01 * i, imu.at(truth))), MAR_OK);
  ASSERT_EQ(host.motions.size(), 500u);
  const mar_motion_sample& m = host.motions.back();
  EXPECT_DOUBLE_EQ(m.t, 0.01 * 499);
  const mf::quat q{m.q[0], m.q[1], m.q[2], m.q[3]};
  EXPECT_LT(total_error_deg(q, truth), 0.5);
  EXPECT_NEAR(m.euler[0], 10 * mf::deg_to_rad, 0.01);
  EXPECT_NEAR(m.euler[1], 20 * mf::deg_to_rad, 0.01);
  EXPECT_NEAR(m.euler[2], 30 * mf::deg_to_rad, 0.01);
  // At rest the gravity-free acceleration is only noise.
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(m.linear_accel[i], 0.0, 0.15);
    EXPECT_NEAR(m.linear_accel_body[i], 0.0, 0.15);
  }
  EXPECT_TRUE(m.flags & MAR_MOTION_REST);
  EXPECT_EQ(m.imu.flags & MAR_IMU_HAS_MAG, MAR_IMU_HAS_MAG);
  stage->stop(stage);
  stage->destroy(stage);
}

TEST(FusionStage, LinearAccelerationFollowsEquations11And12) {
  test_host host;
  mar_error error{};
  mar_stage* stage = create(host, R"({"mode": "paper", "paper_init": "aligned"})", &error);
  ASSERT_NE(stage, nullptr) << error.message;
  synthetic_imu imu(22);
  const mf::quat truth = from_euler_deg(0, 0, 90);
  for (int i = 0; i < 10; ++i) send(stage, imu_sample(0.01 * i, imu.at(truth)));
  // A push of 2 m/s^2 toward north: in the sensor frame it is along rotate(q*, north).
  auto s = imu.at(truth);
  s.accel = s.accel + 2.0 * mf::rotate(mf::conjugate(truth), {0, 1, 0});
  send(stage, imu_sample(0.1, s));
  const mar_motion_sample& m = host.motions.back();
  EXPECT_NEAR(m.linear_accel[0], 0.0, 0.05);
  EXPECT_NEAR(m.linear_accel[1], 2.0, 0.05);
  EXPECT_NEAR(m.linear_accel[2], 0.0, 0.05);
  const mf::vec3 body = mf::rotate(mf::conjugate(truth), {0, 2, 0});
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.linear_accel_body[i], body[i], 0.05);
  stage->destroy(stage);
}

TEST(FusionStage, RestFlagFollowsTheSampleRateInBothModes) {
  for (const char* params : {R"({"mode": "paper"})", "{}"}) {
    SCOPED_TRACE(params);
    test_host host;
    mar_error error{};
    mar_stage* stage = create(host, params, &error);
    ASSERT_NE(stage, nullptr) << error.message;
    synthetic_imu imu(26, 0.003, 0.03, 0.2);
    const double rate = 2000.0 / 7.0;  // BROAD's 285.7 Hz
    int i = 0;
    // 1 s still (shorter than the 1.5 s rest needs), 2 s more, then a shake.
    for (; i < static_cast<int>(1.0 * rate); ++i) send(stage, imu_sample(i / rate, imu.at({})));
    EXPECT_FALSE(host.motions.back().flags & MAR_MOTION_REST);
    for (; i < static_cast<int>(3.0 * rate); ++i) send(stage, imu_sample(i / rate, imu.at({})));
    EXPECT_TRUE(host.motions.back().flags & MAR_MOTION_REST);
    send(stage, imu_sample(i++ / rate, imu.at({}, {1.0, 0.0, 0.0})));
    EXPECT_FALSE(host.motions.back().flags & MAR_MOTION_REST);
    stage->destroy(stage);
  }
}

TEST(FusionStage, BadParamsAreRefusedWithTheField) {
  test_host host;
  mar_error error{};
  EXPECT_EQ(create(host, R"({"rest": {"min_time_s": -1}})", &error), nullptr);
  EXPECT_EQ(error.code, MAR_BAD_PARAMS);
  EXPECT_STREQ(error.message, "rest.min_time_s: must be >= 0.0");
}

TEST(FusionStage, DropsNonFiniteAndNonIncreasingSamples) {
  test_host host;
  mar_error error{};
  mar_stage* stage = create(host, "{}", &error);
  synthetic_imu imu(23);
  const auto s = imu.at({});
  EXPECT_EQ(send(stage, imu_sample(1.0, s)), MAR_OK);
  EXPECT_EQ(send(stage, imu_sample(1.0, s)), MAR_DROPPED);
  auto bad = imu_sample(1.1, s);
  bad.gyro[1] = std::nan("");
  EXPECT_EQ(send(stage, bad), MAR_DROPPED);
  auto huge = imu_sample(1.15, s);
  huge.accel[2] = 1e200;
  EXPECT_EQ(send(stage, huge), MAR_DROPPED);
  EXPECT_EQ(send(stage, imu_sample(1.2, s)), MAR_OK);
  EXPECT_EQ(host.motions.size(), 2u);
  EXPECT_EQ(host.counted, (std::vector<std::string>{"dropped/time_not_increasing", "dropped/non_finite",
                                                    "dropped/out_of_range"}));
  stage->destroy(stage);
}

TEST(FusionStage, AnEarlierTimeStartsANewTimelineInsteadOfStoppingTheStage) {
  // What the sensor stage passes after it took up a clock that had jumped ahead.
  test_host host;
  mar_error error{};
  mar_stage* stage = create(host, "{}", &error);
  synthetic_imu imu(23);
  const auto s = imu.at({});
  EXPECT_EQ(send(stage, imu_sample(1.0, s)), MAR_OK);
  EXPECT_EQ(send(stage, imu_sample(1e15, s)), MAR_OK);
  EXPECT_EQ(send(stage, imu_sample(1.01, s)), MAR_OK);
  EXPECT_EQ(send(stage, imu_sample(1.02, s)), MAR_OK);
  ASSERT_EQ(host.motions.size(), 4u);
  EXPECT_EQ(host.motions.back().t, 1.02);
  EXPECT_EQ(host.counted, (std::vector<std::string>{"time_restarts/"}));
  // The orientation carried across the restart: the hand did not move.
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(host.motions[3].q[k], host.motions[0].q[k], 1e-6) << k;
  stage->destroy(stage);
}

// A replay's next pass jumps from the file's end to its start: fused from the flagged sample on
// as a new stream, the orientation starts afresh instead of converging there over seconds.
TEST(FusionStage, ADiscontinuityStartsTheOrientationAfresh) {
  test_host host, fresh_host;
  mar_error error{};
  mar_stage* stage = create(host, "{}", &error);
  mar_stage* fresh = create(fresh_host, "{}", &error);
  synthetic_imu imu(23);
  const mf::quat tilted = mf::from_rotation_vector({1.0, 0.0, 0.0}, 1.0);  // 57 deg about x
  for (int i = 0; i < 300; ++i) ASSERT_EQ(send(stage, imu_sample(i * 0.01, imu.at(tilted))), MAR_OK);
  mar_imu_sample next = imu_sample(3.0, imu.at({}));
  next.flags |= MAR_IMU_DISCONTINUITY;
  ASSERT_EQ(send(stage, next), MAR_OK);
  ASSERT_EQ(send(fresh, next), MAR_OK);
  const mar_motion_sample& out = host.motions.back();
  EXPECT_TRUE(out.flags & MAR_MOTION_DISCONTINUITY);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(out.q[k], fresh_host.motions.back().q[k], 1e-9) << k;
  EXPECT_EQ(host.counted, (std::vector<std::string>{"discontinuities/"}));
  // Without the flag the same sample is a 57 degree turn the filter has to catch up with.
  test_host plain_host;
  mar_stage* plain = create(plain_host, "{}", &error);
  for (int i = 0; i < 300; ++i) ASSERT_EQ(send(plain, imu_sample(i * 0.01, imu.at(tilted))), MAR_OK);
  ASSERT_EQ(send(plain, imu_sample(3.0, imu.at({}))), MAR_OK);
  double apart = 0.0;
  for (int k = 0; k < 4; ++k)
    apart += std::abs(plain_host.motions.back().q[k] - fresh_host.motions.back().q[k]);
  EXPECT_GT(apart, 0.1);
  EXPECT_FALSE(plain_host.motions.back().flags & MAR_MOTION_DISCONTINUITY);
  for (mar_stage* s : {stage, fresh, plain}) s->destroy(s);
}

// The gyro bias belongs to the sensor: a replay's next pass keeps what was learned, a stream that
// may come from another sensor (a recording spliced from two) learns it afresh.
TEST(FusionStage, AnotherSensorsStreamForgetsTheGyroBias) {
  const mf::vec3 bias{0.012, -0.008, 0.005};
  const auto bias_after = [&](uint32_t flags) {
    test_host host;
    mar_error error{};
    mar_stage* stage = create(host, "{}", &error);
    synthetic_imu imu(24, 0.003, 0.03, 0.2);
    for (int i = 0; i < 1500; ++i) send(stage, imu_sample(0.01 * i, imu.at({}, {}, bias)));
    mar_imu_sample next = imu_sample(15.0, imu.at({}));
    next.flags |= flags;
    send(stage, next);
    const auto* state =
        static_cast<const mar_state_extension*>(stage->get_extension(stage, MARIONETTE_EXT_STATE));
    char buffer[1024];
    state->describe(stage, buffer, sizeof buffer);
    stage->destroy(stage);
    const auto b = nlohmann::json::parse(buffer)["gyro_bias_rads"];
    return mf::vec3{b[0].get<double>(), b[1].get<double>(), b[2].get<double>()};
  };
  const mf::vec3 kept = bias_after(MAR_IMU_DISCONTINUITY);
  const mf::vec3 forgotten = bias_after(MAR_IMU_DISCONTINUITY | MAR_IMU_OTHER_SENSOR);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(kept[i], bias[i], 3e-4) << i;
    EXPECT_NEAR(forgotten[i], 0.0, 1e-4) << i;
  }
}

TEST(FusionStage, GyroBiasIsSavedAndRestored) {
  const auto dir = fresh_dir("fusion-bias");
  const mf::vec3 bias{0.012, -0.008, 0.005};
  {
    test_host host(dir.string());
    mar_error error{};
    mar_stage* stage = create(host, "{}", &error);
    ASSERT_NE(stage, nullptr) << error.message;
    synthetic_imu imu(24, 0.003, 0.03, 0.2);
    for (int i = 0; i < 1500; ++i) send(stage, imu_sample(0.01 * i, imu.at({}, {}, bias)));
    stage->stop(stage);
    stage->destroy(stage);
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "gyro_bias.json"));
  test_host host(dir.string());
  mar_error error{};
  mar_stage* stage = create(host, "{}", &error);
  ASSERT_NE(stage, nullptr);
  const auto* state =
      static_cast<const mar_state_extension*>(stage->get_extension(stage, MARIONETTE_EXT_STATE));
  ASSERT_NE(state, nullptr);
  char buffer[1024];
  state->describe(stage, buffer, sizeof buffer);
  const auto described = nlohmann::json::parse(buffer);
  EXPECT_EQ(described["restored"], true);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(described["gyro_bias_rads"][i].get<double>(), bias[i], 3e-4);
  // The first motion sample already has the restored bias removed.
  synthetic_imu imu(25);
  send(stage, imu_sample(0.0, imu.at({}, {}, bias)));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(host.motions.back().gyro_bias[i], bias[i], 3e-4);
  stage->destroy(stage);
}

TEST(FusionStage, ACorruptBiasFileIsIgnoredWithAWarning) {
  const auto dir = fresh_dir("fusion-bias-corrupt");
  std::ofstream(dir / "gyro_bias.json") << "{not json";
  test_host host(dir.string());
  mar_error error{};
  mar_stage* stage = create(host, "{}", &error);
  ASSERT_NE(stage, nullptr);
  ASSERT_EQ(host.logs.size(), 1u);
  EXPECT_NE(host.logs[0].find("ignoring"), std::string::npos);
  stage->destroy(stage);
}
