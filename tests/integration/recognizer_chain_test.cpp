// The real sensor, fusion and recognizer modules in the real daemon: real air-drawn digits
// (data/demo, android-digits, MIT) streamed into sensor.tcp come out as `recognized` events on
// /ws (topic gesture), and a class added over REST is recognized from then on, without a restart.
#include <gtest/gtest.h>

#include <algorithm>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;

namespace recognizer_chain_test {

json recognizer_pipeline(const json& recognizer_params = json::object()) {
  return plugin_config(json::array({
      {{"id", "sensor"}, {"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}},
      {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
      {{"id", "recognizer"}, {"stage", "recognizer.dtw"}, {"params", recognizer_params}},
  }));
}

json demo_class(const std::string& name) {
  const json templates = demo_templates();  // held: a loop over a temporary's member dangles
  for (const auto& c : templates["classes"])
    if (c["name"] == name) return c;
  throw std::runtime_error("no class " + name + " in data/demo/templates.json");
}

// The gesture's final events (recognized or rejected), read from /ws until `count` arrived.
std::vector<json> final_events(ws_client& ws, size_t count, std::chrono::milliseconds within = 30s) {
  std::vector<json> out;
  read_until(ws, within, [&](const json& m) {
    if (m["type"] == "gesture" && (m["event"] == "recognized" || m["event"] == "rejected")) out.push_back(m);
    return out.size() >= count;
  });
  return out;
}

// Where each recording of the demo's replay lies (data/demo/README.md), sensor time in s.
struct demo_gesture {
  const char* name;
  double start, end;
};
constexpr demo_gesture digit0_11{"digit0", 0.32, 4.11}, digit1_11{"digit1", 5.06, 7.61},
    digit4_11{"digit4", 10.15, 14.24}, digit0_12{"digit0", 15.21, 19.22};

void expect_segment(const json& e, const demo_gesture& g) {
  EXPECT_NEAR(e["start_t"].get<double>(), g.start, 0.5) << e.dump();
  EXPECT_NEAR(e["end_t"].get<double>(), g.end, 0.5) << e.dump();
}

TEST(RecognizerChain, ReplayedDigitsAreRecognizedOnTheGestureTopic) {
  daemon_process d(recognizer_pipeline());
  const uint16_t sensor_port = logged_sensor_port(d);
  ASSERT_EQ(import_template_classes(d.port(), demo_templates()["classes"]), 201u);
  ws_client ws(d.port(), "/ws?topics=gesture");
  ASSERT_TRUE(ws.read_json(10s));  // skeleton

  // The replay's first four recordings: digit0/11 (rejected, data/demo/README.md: its nearest
  // template a digit 0 just over the threshold), digit1/11, digit4/11 and digit0/12.
  const csv_recording rec = read_csv_recording(demo_replay_path());
  csv_sensor_feed feed(sensor_port, rec.header);
  std::vector<json> all;
  std::thread sender([&] { feed.send(rec, 0.0, 20.3); });
  read_until(ws, 40s, [&](const json& m) {
    all.push_back(m);
    return std::count_if(all.begin(), all.end(), [](const json& e) { return e["event"] == "recognized"; }) >=
           3;
  });
  sender.join();

  std::vector<json> recognized, rejected, partials_before_last;
  for (const auto& e : all) {
    if (e["event"] == "recognized") recognized.push_back(e);
    if (e["event"] == "rejected") rejected.push_back(e);
    if (e["event"] == "partial" && recognized.size() == 2) partials_before_last.push_back(e);
  }
  ASSERT_EQ(recognized.size(), 3u) << d.stderr_text();
  const demo_gesture expected[] = {digit1_11, digit4_11, digit0_12};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(recognized[i]["name"], expected[i].name) << recognized[i].dump();
    expect_segment(recognized[i], expected[i]);
    EXPECT_LE(recognized[i]["distance"].get<double>(), recognized[i]["threshold"].get<double>());
    EXPECT_GT(recognized[i]["features"]["speed"].get<double>(), 0.0);
  }
  // The one gesture not recognized is the first digit 0, and its nearest class is digit0.
  ASSERT_LE(rejected.size(), 1u);
  for (const auto& e : rejected) {
    expect_segment(e, digit0_11);
    ASSERT_FALSE(e["candidates"].empty()) << e.dump();
    EXPECT_EQ(e["candidates"][0]["name"], "digit0") << e.dump();
  }
  // Early recognition: partial events lead with the class before the gesture ends.
  ASSERT_FALSE(partials_before_last.empty());
  EXPECT_EQ(partials_before_last.back()["name"], "digit0");
  EXPECT_LT(partials_before_last.back()["t"].get<double>(), recognized[2]["t"].get<double>());
  // Every gesture started and ended once.
  const auto count = [&](const char* event) {
    return std::count_if(all.begin(), all.end(), [&](const json& e) { return e["event"] == event; });
  };
  EXPECT_EQ(count("start"), 4);
  EXPECT_EQ(count("end"), 4);

  const json stage = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage_value(stage, "dropped"), 0.0) << stage.dump();
}

TEST(RecognizerChain, AClassAddedOverRestIsRecognizedWithoutARestart) {
  daemon_process d(recognizer_pipeline());
  const uint16_t sensor_port = logged_sensor_port(d);
  ASSERT_EQ(import_template_classes(d.port(), json::array({demo_class("digit1"), demo_class("digit4")})),
            201u);
  ws_client ws(d.port(), "/ws?topics=gesture");
  ASSERT_TRUE(ws.read_json(10s));

  const csv_recording rec = read_csv_recording(demo_replay_path());
  csv_sensor_feed feed(sensor_port, rec.header);
  // Before: a digit 0 is none of the known classes. The stream stops in the rest after it, so
  // the class arrives between two gestures of one continuous recording (a splice of two parts
  // of it would disturb the fusion stage, and with it the segmentation).
  std::thread before([&] { feed.send(rec, 0.0, 5.0); });
  const std::vector<json> first = final_events(ws, 1);
  before.join();
  ASSERT_EQ(first.size(), 1u) << d.stderr_text();
  EXPECT_EQ(first[0]["event"], "rejected") << first[0].dump();
  expect_segment(first[0], digit0_11);
  EXPECT_GT(first[0]["distance"].get<double>(), first[0]["threshold"].get<double>()) << first[0].dump();

  // The class arrives over REST while the pipeline runs.
  ASSERT_EQ(import_template_classes(d.port(), json::array({demo_class("digit0")})), 201u);
  const json listed = http_get(d.port(), "/api/templates").json();
  ASSERT_EQ(listed["templates"].size(), 3u);

  // After: the next digit 0 is recognized, and the classes there before still are.
  std::thread after([&] { feed.send(rec, 5.0, 20.3); });
  const std::vector<json> second = final_events(ws, 3);
  after.join();
  ASSERT_EQ(second.size(), 3u) << d.stderr_text();
  const demo_gesture expected[] = {digit1_11, digit4_11, digit0_12};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(second[i]["event"], "recognized") << second[i].dump();
    EXPECT_EQ(second[i]["name"], expected[i].name) << second[i].dump();
    expect_segment(second[i], expected[i]);
  }
}

// Template adaptation through the daemon: each recognition joins its class as a recent example,
// which the REST resources show; a rejected gesture joins nothing.
TEST(RecognizerChain, WithAdaptationEachRecognitionJoinsItsClass) {
  daemon_process d(recognizer_pipeline({{"training", {{"recent_examples", 1}}}}));
  const uint16_t sensor_port = logged_sensor_port(d);
  ASSERT_EQ(import_template_classes(d.port(), demo_templates()["classes"]), 201u);
  ws_client ws(d.port(), "/ws?topics=gesture");
  ASSERT_TRUE(ws.read_json(10s));

  const csv_recording rec = read_csv_recording(demo_replay_path());
  csv_sensor_feed feed(sensor_port, rec.header);
  std::thread sender([&] { feed.send(rec, 0.0, 20.3); });
  const std::vector<json> events = final_events(ws, 4);
  sender.join();
  ASSERT_EQ(events.size(), 4u) << d.stderr_text();
  EXPECT_EQ(events[0]["event"], "rejected") << events[0].dump();  // digit0/11, as without adaptation
  const demo_gesture expected[] = {digit1_11, digit4_11, digit0_12};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(events[i + 1]["event"], "recognized") << events[i + 1].dump();
    EXPECT_EQ(events[i + 1]["name"], expected[i].name) << events[i + 1].dump();
  }
  // digit1 and digit4 were recognized once each, digit0 once (its first one was rejected): each
  // class now holds its five examples and one adapted.
  const json listed = http_get(d.port(), "/api/templates").json();
  ASSERT_EQ(listed["templates"].size(), 3u);
  for (const auto& c : listed["templates"]) {
    EXPECT_EQ(c["example_count"], 6) << c.dump();
    EXPECT_EQ(c["adapted_examples"].size(), 1u) << c.dump();
  }
  const json digit0 = http_get(d.port(), "/api/templates/digit0").json();
  EXPECT_EQ(digit0["examples"].back().value("adapted", false), true) << digit0["examples"].back()["id"];
}

}  // namespace recognizer_chain_test
