// Durable edits against the real daemon with the real chain: an edit's reply comes once its write
// is on disk (the file already holds the change when the reply arrives), poses keep flowing to a
// WebSocket client while edits are written, and a write that fails for a real reason (a folder
// where the store's file goes) is answered 500 naming the file, with the change undone.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string source_dir = MARIONETTE_SOURCE_DIR;

json real_chain_config() {
  json cfg = test_config(json::array(
      {{{"id", "sensor"},
        {"stage", "sensor.replay"},
        {"params",
         {{"file", source_dir + "/data/demo/digits-replay.csv"}, {"loop", true}, {"rate", "realtime"}}}},
       {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
       {{"id", "recognizer"}, {"stage", "recognizer.dtw"}, {"params", json::object()}},
       {{"id", "synthesizer"},
        {"stage", "synthesizer.ica"},
        {"params", {{"clips_dir", source_dir + "/data/clips"}}}}}));
  cfg["plugin_dirs"] = {std::string(MARIONETTE_BINARY_DIR) + "/plugins"};
  return cfg;
}

// A real example of the demo's first class, cut short.
json demo_example() {
  std::ifstream in(source_dir + "/data/demo/templates.json");
  const json exported = json::parse(in);
  const json& e = exported["classes"][0]["examples"][0];
  json rows = json::array(), t = json::array();
  for (size_t r = 0; r < 40 && r < e["features"].size(); ++r) {
    rows.push_back(e["features"][r]);
    t.push_back(e["t"][r]);
  }
  return {{"features", rows}, {"t", t}};
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The example ids of class `name` in the store file as it is on disk now.
std::vector<std::string> ids_on_disk(const fs::path& file, const std::string& name) {
  std::vector<std::string> ids;
  const json doc = json::parse(read_all(file));
  for (const json& c : doc["classes"])
    if (c["name"] == name)
      for (const json& e : c["examples"]) ids.push_back(e["id"].get<std::string>());
  return ids;
}

// Reads poses on its own thread and keeps the longest gap between two of them.
class pose_watch {
 public:
  explicit pose_watch(uint16_t port) : ws_(port, "/ws?topics=pose") {
    thread_ = std::thread([this] {
      auto last = std::chrono::steady_clock::now();
      while (!stop_) {
        auto m = ws_.read_json(2s);
        if (!m) break;
        if ((*m)["type"] != "pose") continue;
        const auto now = std::chrono::steady_clock::now();
        if (poses_++ > 0) longest_gap_us_ = std::max<int64_t>(longest_gap_us_, (now - last) / 1us);
        last = now;
      }
    });
  }
  ~pose_watch() {
    stop_ = true;
    thread_.join();
  }
  uint64_t poses() const { return poses_; }
  std::chrono::microseconds longest_gap() const { return std::chrono::microseconds(longest_gap_us_.load()); }
  void restart_gap() { longest_gap_us_ = 0; }

 private:
  ws_client ws_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> poses_{0};
  std::atomic<int64_t> longest_gap_us_{0};
  std::thread thread_;
};

TEST(DurableEdit, EachReplyComesOnceTheEditIsOnDiskWhilePosesKeepFlowing) {
  daemon_process d(real_chain_config());
  const fs::path store = d.dir() / "data" / "default" / "recognizer" / "templates.json";
  const json example = demo_example();
  ASSERT_EQ(http_request(d.port(), "POST", "/api/templates",
                         json{{"name", "wave"}, {"examples", json::array({example, example})}}.dump())
                .status,
            201u);
  pose_watch poses(d.port());
  for (int i = 0; i < 200 && poses.poses() < 10; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_GE(poses.poses(), 10u) << "no poses before the edits";
  poses.restart_gap();
  const uint64_t before = poses.poses();
  const auto started = std::chrono::steady_clock::now();
  // Edits one after another: each reply must find its example in the file already.
  for (int i = 0; i < 30; ++i) {
    json body = example;
    body["id"] = "x" + std::to_string(i);
    const http_result r = http_request(d.port(), "POST", "/api/templates/wave/examples", body.dump());
    ASSERT_EQ(r.status, 201u) << r.body;
    const auto on_disk = ids_on_disk(store, "wave");
    EXPECT_NE(std::find(on_disk.begin(), on_disk.end(), "x" + std::to_string(i)), on_disk.end())
        << "the reply to example x" << i << " came before its write";
  }
  // Whole imports beside them: the set replaced, answered once written.
  for (int i = 0; i < 5; ++i) {
    json classes =
        json::array({{{"name", "wave"}, {"examples", json::array({example, example})}},
                     {{"name", "imported" + std::to_string(i)}, {"examples", json::array({example})}}});
    const http_result r = http_request(d.port(), "POST", "/api/templates",
                                       json{{"classes", classes}, {"replace", true}}.dump());
    ASSERT_EQ(r.status / 100, 2u) << r.body;
    const json doc = json::parse(read_all(store));
    ASSERT_EQ(doc["classes"].size(), 2u);
    EXPECT_EQ(doc["classes"][1]["name"], "imported" + std::to_string(i));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::this_thread::sleep_for(200ms);
  // The replay runs at the recording's rate (about 100 Hz): the poses went on through the edits.
  EXPECT_GT(static_cast<double>(poses.poses() - before), 0.5 * 100 * seconds)
      << poses.poses() - before << " poses in " << seconds << " s of edits";
  EXPECT_LT(poses.longest_gap(), 250ms);
}

// A whole import is read, checked and trained on the recognizer's worker thread: the pipeline
// thread (marionette_pipeline_posted_seconds) holds it only for the merge, a small share of the
// request's time; its refusals come from either side with their reasons.
TEST(DurableEdit, AWholeImportHoldsThePipelineThreadOnlyForItsMerge) {
  daemon_process d(real_chain_config());
  std::ifstream in(source_dir + "/data/demo/templates.json");
  const json demo = json::parse(in);
  json classes = json::array();
  // The demo's whole set (640 kB, within server.max_body_bytes) under names of its own.
  for (json c : demo["classes"]) {
    c["name"] = c["name"].get<std::string>() + "-imported";
    classes.push_back(c);
  }
  const auto posted = [&] {
    return metric_value(http_get(d.port(), "/metrics").body, "marionette_pipeline_posted_seconds_sum", {})
        .value_or(-1);
  };
  const double before = posted();
  ASSERT_GE(before, 0) << "no marionette_pipeline_posted_seconds in /metrics";
  const auto started = std::chrono::steady_clock::now();
  const http_result r = http_request(d.port(), "POST", "/api/templates", json{{"classes", classes}}.dump());
  const double request_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(r.status, 201u) << r.body;
  EXPECT_EQ(r.json()["imported"], classes.size());
  const double held_s = posted() - before;
  std::printf("import figures: %zu classes, request %.1f ms, pipeline thread %.2f ms\n", classes.size(),
              request_s * 1000, held_s * 1000);
  EXPECT_LT(held_s, request_s / 3) << "the pipeline thread held the import for most of its time";
  // The same names again: refused on the pipeline thread, which knows the classes (409).
  const http_result again =
      http_request(d.port(), "POST", "/api/templates", json{{"classes", classes}}.dump());
  EXPECT_EQ(again.status, 409u) << again.body;
  // A malformed set: refused by the worker with the reader's reason (422), nothing changed.
  json bad = classes;
  bad[0]["examples"][0]["features"] = "not rows";
  bad[0]["name"] = "other";
  const http_result refused = http_request(d.port(), "POST", "/api/templates", json{{"classes", bad}}.dump());
  EXPECT_EQ(refused.status, 422u) << refused.body;
  EXPECT_EQ(http_get(d.port(), "/api/templates").json()["templates"].size(), classes.size());
}

// The summary of class `name` with "own": the ids of the user's examples (the replay's gestures
// may be adopted into it as well, template adaptation being on).
json own_class(daemon_process& d, const std::string& name) {
  const json all = http_get(d.port(), "/api/templates").json();
  for (json c : all["templates"])
    if (c["name"] == name) {
      json own = json::array();
      for (const auto& id : c["examples"])
        if (std::find(c["adapted_examples"].begin(), c["adapted_examples"].end(), id) ==
            c["adapted_examples"].end())
          own.push_back(id);
      c["own"] = own;
      return c;
    }
  return json::object();
}

// A full-length example of the demo's classes, as exported (its id left out), by index (modulo
// the counts the demo has).
json whole_demo_example(std::size_t index, std::size_t example) {
  std::ifstream in(source_dir + "/data/demo/templates.json");
  const json classes = json::parse(in)["classes"];
  const json& c = classes[index % classes.size()];
  json e = c["examples"][example % c["examples"].size()];
  e.erase("id");
  return e;
}

TEST(DurableEdit, AnAddedExampleIsTrainedOffThePipelineThread) {
  daemon_process d(real_chain_config());
  // A class of 20 full-length examples: each added one costs 20 DTW comparisons to retrain it.
  json examples = json::array();
  for (std::size_t k = 0; k < 20; ++k) examples.push_back(whole_demo_example(k, k / 3));
  ASSERT_EQ(
      http_request(d.port(), "POST", "/api/templates", json{{"name", "many"}, {"examples", examples}}.dump())
          .status,
      201u);
  const auto posted = [&] {
    return metric_value(http_get(d.port(), "/metrics").body, "marionette_pipeline_posted_seconds_sum", {})
        .value_or(-1);
  };
  const double before = posted();
  double request_s = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    const auto started = std::chrono::steady_clock::now();
    const http_result r =
        http_request(d.port(), "POST", "/api/templates/many/examples", whole_demo_example(k, 1).dump());
    request_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    ASSERT_EQ(r.status, 201u) << r.body;
  }
  const double held_s = posted() - before;
  std::printf("example figures: 4 examples, requests %.1f ms, pipeline thread %.2f ms\n", request_s * 1000,
              held_s * 1000);
  EXPECT_LT(held_s, request_s / 3) << "the pipeline thread held the retraining";
  // Each example is in the class, trained as if added one at a time: its evidence has a distance
  // for every one of the user's examples but the template.
  const json many = own_class(d, "many");
  EXPECT_EQ(many["own"].size(), 24u);
  EXPECT_EQ(many["training_distances"].size(), 23u);
}

TEST(DurableEdit, ExamplesAddedAtOnceAreAllKeptAndTrainedOnTheLatestClass) {
  daemon_process d(real_chain_config());
  ASSERT_EQ(
      http_request(d.port(), "POST", "/api/templates",
                   json{{"name", "burst"}, {"examples", json::array({whole_demo_example(0, 0)})}}.dump())
          .status,
      201u);
  // Eight requests at once: their copies of the class are taken before the first is applied, so
  // all but one find it changed and are trained again on the class as it then is.
  std::vector<std::thread> clients;
  std::atomic<int> created{0};
  std::vector<std::string> ids(8);
  for (std::size_t k = 0; k < 8; ++k)
    clients.emplace_back([&, k] {
      const http_result r =
          http_request(d.port(), "POST", "/api/templates/burst/examples", whole_demo_example(k, 1).dump());
      if (r.status == 201u) ++created;
    });
  for (auto& t : clients) t.join();
  EXPECT_EQ(created, 8);
  const json burst = own_class(d, "burst");
  std::set<std::string> unique;
  for (const auto& id : burst["own"]) unique.insert(id.get<std::string>());
  EXPECT_EQ(unique.size(), 9u);
  EXPECT_EQ(burst["training_distances"].size(), 8u);
  // What is on disk is what is in memory.
  const auto on_disk = ids_on_disk(d.dir() / "data" / "default" / "recognizer" / "templates.json", "burst");
  for (const auto& id : unique) EXPECT_NE(std::find(on_disk.begin(), on_disk.end(), id), on_disk.end()) << id;
}

TEST(DurableEdit, AWriteThatFailsIsAnswered500NamingTheFileAndTheEditIsUndone) {
  daemon_process d(real_chain_config());
  const fs::path store = d.dir() / "data" / "default" / "recognizer" / "templates.json";
  const json example = demo_example();
  ASSERT_EQ(http_request(d.port(), "POST", "/api/templates",
                         json{{"name", "wave"}, {"examples", json::array({example, example})}}.dump())
                .status,
            201u);
  // A folder where the store's file goes: the rename over it fails (EISDIR), as a real fault.
  fs::remove(store);
  fs::create_directories(store / "in-the-way");
  const http_result failed = http_request(d.port(), "POST", "/api/templates/wave/examples", example.dump());
  EXPECT_EQ(failed.status, 500u) << failed.body;
  EXPECT_EQ(failed.json(), (json{{"error", "cannot save"}, {"detail", "templates.json: Is a directory"}}));
  // Memory is as the disk had it before: the class still has its two examples.
  const json wave = http_get(d.port(), "/api/templates/wave").json();
  EXPECT_EQ(wave["example_count"], 2);
  const http_result import = http_request(
      d.port(), "POST", "/api/templates",
      json{{"classes", json::array({{{"name", "other"}, {"examples", json::array({example})}}})}}.dump());
  EXPECT_EQ(import.status, 500u) << import.body;
  EXPECT_EQ(http_get(d.port(), "/api/templates").json()["templates"].size(), 1u);
  // The file can be written again: the next edit lands, on top of the state that was kept.
  fs::remove_all(store);
  const http_result again = http_request(d.port(), "POST", "/api/templates/wave/examples", example.dump());
  ASSERT_EQ(again.status, 201u) << again.body;
  EXPECT_EQ(ids_on_disk(store, "wave").size(), 3u);
  EXPECT_NE(d.stderr_text().find("templates.json: Is a directory"), std::string::npos);
}

TEST(DurableEdit, AMappingEditIsOnDiskWhenItsReplyComes) {
  daemon_process d(real_chain_config());
  const fs::path file = d.dir() / "data" / "default" / "synthesizer" / "mappings.json";
  for (int i = 1; i <= 10; ++i) {
    const json body = {{"id", "m1"},        {"mode", "gesture"},      {"gesture", "digit0"},
                       {"clip", "walk"},    {"joints", {"rightLeg"}}, {"operation", "blend"},
                       {"alpha", i / 10.0}, {"components", 1}};
    const http_result r = http_request(d.port(), i == 1 ? "POST" : "PUT",
                                       i == 1 ? "/api/mappings" : "/api/mappings/m1", body.dump());
    ASSERT_EQ(r.status / 100, 2u) << r.body;
    const json doc = json::parse(read_all(file));
    ASSERT_EQ(doc["mappings"].size(), 1u);
    EXPECT_DOUBLE_EQ(doc["mappings"][0]["alpha"].get<double>(), i / 10.0);
  }
}

}  // namespace
