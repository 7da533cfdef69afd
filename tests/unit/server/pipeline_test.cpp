#include "pipeline/pipeline.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <mutex>
#include <thread>

#include "test_stages.hpp"

namespace config = marionette::config;
namespace pipeline = marionette::pipeline;
using nlohmann::json;

namespace {

config::pipeline_config make_config(const std::string& stages_json) {
  const auto cfg = config::parse(json{{"pipeline", json::parse(stages_json)}}, "test.json");
  return cfg.pipelines[0];
}

std::string startup_error_of(const std::string& stages_json, const marionette::registry::registry& reg) {
  pipeline::pipeline p(make_config(stages_json), "test.json",
                       ::testing::TempDir() + "marionette-pipeline-test");
  try {
    p.build(reg);
    p.start();
  } catch (const pipeline::startup_error& e) {
    return e.what();
  }
  return "ok";
}

}  // namespace

// Outside the anonymous namespace: gtest derives each test from it (-Wsubobject-linkage).
class PipelineTest : public ::testing::Test {
 protected:
  void SetUp() override { reg_.add_static(test_stages_entry(), "test-stages"); }
  marionette::registry::registry reg_;
};

TEST_F(PipelineTest, RequiredStageFailuresStopStartUpNamingFileStageAndReason) {
  EXPECT_EQ(startup_error_of(R"([{"id": "s", "stage": "test.source", "params": {"rate_hz": "fast"}}])", reg_),
            "test.json: pipeline[0] (stage \"s\", test.source): bad_params: pipeline[0].params.rate_hz: "
            "expected number, got string");
  EXPECT_EQ(startup_error_of(R"([{"id": "s", "stage": "test.source", "params": {"rate": 1}}])", reg_),
            "test.json: pipeline[0] (stage \"s\", test.source): bad_params: pipeline[0].params.rate: unknown "
            "field");
  EXPECT_EQ(startup_error_of(R"([{"id": "x", "stage": "sensor.nothing"}])", reg_),
            "test.json: pipeline[0] (stage \"x\", sensor.nothing): not_found: no loaded plugin provides this "
            "stage");
  EXPECT_EQ(
      startup_error_of(R"([{"id": "f", "stage": "test.failing", "params": {"fail_in": "create"}}])", reg_),
      "test.json: pipeline[0] (stage \"f\", test.failing): bad_params: pipeline[0].params.fail_in: asked to "
      "fail "
      "in create");
  // A param read as the wrong type in the constructor is a bad param too, not a failed create.
  EXPECT_EQ(
      startup_error_of(R"([{"id": "f", "stage": "test.failing", "params": {"fail_in": "param_type"}}])", reg_)
          .rfind("test.json: pipeline[0] (stage \"f\", test.failing): bad_params: pipeline[0].params.", 0),
      0u);
  EXPECT_EQ(
      startup_error_of(R"([{"id": "f", "stage": "test.failing", "params": {"fail_in": "start"}}])", reg_),
      "test.json: pipeline[0] (stage \"f\", test.failing): start_failed: asked to fail in start");
}

// What tick() and stop() throw has nowhere to go but the counters and the log; a process() error
// without a message still says what failed.
TEST_F(PipelineTest, FailuresWithoutAStatusAreCountedAndSaid) {
  pipeline::pipeline p(make_config(R"([
      {"id": "s", "stage": "test.source", "params": {"count": 5, "rate_hz": 1000}},
      {"id": "t", "stage": "test.failing", "params": {"fail_in": "tick"}},
      {"id": "q", "stage": "test.failing", "params": {"fail_in": "silently"}},
      {"id": "x", "stage": "test.failing", "params": {"fail_in": "stop"}}])"),
                       "test.json", ::testing::TempDir() + "marionette-pipeline-test");
  p.build(reg_);
  p.start();
  for (int i = 0; i < 400 && (p.stages()[1]->counters.snapshot().named[{"errors", "tick"}] < 3 ||
                              p.stages()[2]->counters.errors.load() < 5);
       ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  const auto ticked = p.stages()[1]->counters.snapshot();
  EXPECT_GE((ticked.named.at({"errors", "tick"})), 3u);
  EXPECT_GE(ticked.errors, 3u);
  const auto silent = p.stages()[2]->counters.snapshot();
  EXPECT_EQ(silent.errors, 5u);
  EXPECT_EQ(silent.last_error, "process() returned an error without a message");
  p.stop();
  EXPECT_EQ((p.stages()[3]->counters.snapshot().named.at({"errors", "stop"})), 1u);
}

TEST_F(PipelineTest, OptionalStagesThatFailAreLeftOutWithTheirStatus) {
  pipeline::pipeline p(make_config(R"([
      {"id": "s", "stage": "test.source", "params": {"count": 5, "rate_hz": 1000}},
      {"id": "f", "stage": "test.failing", "params": {"fail_in": "start"}, "required": false},
      {"id": "p", "stage": "test.poser"}])"),
                       "test.json", ::testing::TempDir() + "marionette-pipeline-test");
  p.build(reg_);
  p.start();
  const auto j = p.describe();
  EXPECT_EQ(j["stages"][1]["status"], "start_failed");
  EXPECT_EQ(j["stages"][1]["reason"], "asked to fail in start");
  p.stop();
}

TEST_F(PipelineTest, MessagesFlowDownstreamAndAreCounted) {
  pipeline::pipeline p(make_config(R"([
      {"id": "s", "stage": "test.source", "params": {"count": 50, "rate_hz": 5000}},
      {"id": "p", "stage": "test.poser", "params": {"gesture_every": 10}},
      {"id": "f", "stage": "test.failing", "params": {"fail_in": "process"}}])"),
                       "test.json", ::testing::TempDir() + "marionette-pipeline-test");
  std::mutex m;
  std::vector<mar_message_type> seen;
  std::vector<double> pose_t;
  std::thread::id observer_thread;
  p.set_observer([&](const mar_message& msg, const pipeline::stage_slot&) {
    std::lock_guard lock(m);
    seen.push_back(msg.type);
    observer_thread = std::this_thread::get_id();
    if (msg.type == MAR_MSG_POSE) pose_t.push_back(msg.as.pose->t);
  });
  p.build(reg_);
  p.start();
  for (int i = 0; i < 400 && p.stages()[1]->counters.received.load() < 50; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  p.stop();

  const auto& st = p.stages();
  EXPECT_EQ(st[0]->counters.emitted.load(), 50u);
  EXPECT_EQ(st[1]->counters.received.load(), 50u);   // IMU samples
  EXPECT_EQ(st[1]->counters.emitted.load(), 55u);    // 50 poses + 5 gestures
  EXPECT_EQ(st[2]->counters.received.load(), 100u);  // 50 IMU + 50 poses (it accepts both)
  EXPECT_EQ(st[2]->counters.errors.load(), 100u);    // and fails on each
  EXPECT_EQ(st[2]->counters.snapshot().last_error, "asked to fail in process");
  std::lock_guard lock(m);
  EXPECT_EQ(seen.size(), 105u);
  ASSERT_EQ(pose_t.size(), 50u);
  for (size_t i = 0; i < pose_t.size(); ++i) EXPECT_DOUBLE_EQ(pose_t[i], static_cast<double>(i) / 5000.0);
  EXPECT_NE(observer_thread, std::this_thread::get_id());
}

TEST_F(PipelineTest, PostRunsOnThePipelineThreadOnlyWhileRunning) {
  pipeline::pipeline p(make_config(R"([{"id": "p", "stage": "test.poser"}])"), "test.json",
                       ::testing::TempDir() + "marionette-pipeline-test");
  p.build(reg_);
  EXPECT_FALSE(p.post([] {}));
  p.start();
  std::promise<std::thread::id> where;
  ASSERT_TRUE(p.post([&] { where.set_value(std::this_thread::get_id()); }));
  EXPECT_NE(where.get_future().get(), std::this_thread::get_id());
  p.stop();
  EXPECT_FALSE(p.post([] {}));
}

TEST_F(PipelineTest, AFullQueueDropsAndCounts) {
  auto cfg = make_config(R"([
      {"id": "s", "stage": "test.source", "params": {"count": 2000, "rate_hz": 100000}},
      {"id": "p", "stage": "test.poser"}])");
  cfg.queue_limit = 1;
  pipeline::pipeline p(cfg, "test.json", ::testing::TempDir() + "marionette-pipeline-test");
  // Keep the pipeline thread busy so the source's samples pile up.
  p.set_observer([](const mar_message&, const pipeline::stage_slot&) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  });
  p.build(reg_);
  p.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  p.stop();
  const auto c = p.stages()[0]->counters.snapshot();
  EXPECT_GT(p.queue_dropped(), 0u);
  EXPECT_EQ(c.dropped, p.queue_dropped());
  EXPECT_EQ((c.named.at({"dropped", "queue_full"})), p.queue_dropped());
  // emitted counts what the pipeline took: a refused message is dropped, not emitted (a source
  // that retries it would count it twice).
  EXPECT_EQ(p.stages()[1]->counters.received.load(), c.emitted);
}

// A stage that names its inputs receives only what they emit: a filter after a stage can replace
// its output instead of doubling the traffic downstream.
TEST_F(PipelineTest, ExplicitInputsReceiveOnlyFromTheStagesTheyName) {
  pipeline::pipeline p(make_config(R"([
      {"id": "s", "stage": "test.source", "params": {"count": 50, "rate_hz": 5000}},
      {"id": "p", "stage": "test.poser"},
      {"id": "poses", "stage": "test.failing", "params": {"fail_in": "never"}, "inputs": ["p"]},
      {"id": "samples", "stage": "test.failing", "params": {"fail_in": "never"}, "inputs": ["s"]},
      {"id": "all", "stage": "test.failing", "params": {"fail_in": "never"}}])"),
                       "test.json", ::testing::TempDir() + "marionette-pipeline-test");
  p.build(reg_);
  p.start();
  for (int i = 0; i < 400 && p.stages()[4]->counters.received.load() < 100; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  p.stop();
  const auto& st = p.stages();
  EXPECT_EQ(st[2]->counters.received.load(), 50u);   // the poses only
  EXPECT_EQ(st[3]->counters.received.load(), 50u);   // the samples only
  EXPECT_EQ(st[4]->counters.received.load(), 100u);  // every earlier stage, as without "inputs"
  const json j = p.describe();
  EXPECT_EQ(j["stages"][2]["inputs"], json::array({"p"}));
  EXPECT_TRUE(j["stages"][4]["inputs"].is_null());
  EXPECT_EQ(j["edges"], json::parse(R"([
      {"from": "s", "to": "p", "types": ["imu"]},
      {"from": "s", "to": "samples", "types": ["imu"]},
      {"from": "s", "to": "all", "types": ["imu"]},
      {"from": "p", "to": "poses", "types": ["pose"]},
      {"from": "p", "to": "all", "types": ["pose"]}])"));
}

TEST_F(PipelineTest, InputsThatCannotFeedTheStageStopStartUp) {
  EXPECT_EQ(startup_error_of(R"([
      {"id": "s", "stage": "test.source"},
      {"id": "p", "stage": "test.poser"},
      {"id": "q", "stage": "test.poser", "inputs": ["p"]}])",
                             reg_),
            "test.json: pipeline[2].inputs: p emits [\"gesture\",\"pose\"] and test.poser accepts "
            "[\"imu\",\"motion\"]: it would receive nothing");
  EXPECT_EQ(startup_error_of(R"([
      {"id": "f", "stage": "test.failing", "params": {"fail_in": "never"}},
      {"id": "q", "stage": "test.poser", "inputs": ["f"]}])",
                             reg_),
            "test.json: pipeline[1].inputs: f emits nothing and test.poser accepts [\"imu\",\"motion\"]: it "
            "would receive nothing");
}
