#include <gtest/gtest.h>

#include <algorithm>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "recognizer_stage.hpp"
#include "synthetic_gesture.hpp"

using namespace marionette::recognizer;
using recognizer_test::synthetic_gesture;

namespace {

// A tiny host: records emitted gesture events; counters and logs go nowhere.
struct test_host {
  struct event {
    mar_gesture_kind kind;
    std::string name;
    double distance, speed;
  };
  mar_host table{};
  std::string dir;
  std::vector<event> events;

  explicit test_host(std::string data_dir) : dir(std::move(data_dir)) {
    table.struct_size = sizeof(mar_host);
    table.host_data = this;
    table.log = [](const mar_host*, mar_log_level, const char*) {};
    table.emit = [](const mar_host* h, const mar_message* m) {
      auto* self = static_cast<test_host*>(h->host_data);
      if (m->type == MAR_MSG_GESTURE) {
        const auto* g = m->as.gesture;
        self->events.push_back({g->kind, g->name ? g->name : "", g->distance, g->speed});
      }
      return MAR_OK;
    };
    table.now = [](const mar_host*) { return 0.0; };
    table.count = [](const mar_host*, const char*, const char*, uint64_t) {};
    table.gauge = [](const mar_host*, const char*, double) {};
    table.peer_extension = [](const mar_host*, const char*, mar_stage**) -> const void* { return nullptr; };
    table.data_dir = dir.c_str();
    table.stage_id = "recognizer";
    table.pipeline_name = "test";
  }
};

// The stage as the daemon sees it: created through the plugin entry, driven through the ABI.
struct live_stage {
  mar_stage* stage = nullptr;
  explicit live_stage(test_host& host, const std::string& params = "{}") {
    const auto* entry = recognizer_plugin_entry();
    const auto* factory =
        static_cast<const mar_stage_factory*>(entry->get_factory(MARIONETTE_STAGE_FACTORY_ID));
    EXPECT_EQ(std::string(factory->descriptor(factory, 0)->id), "recognizer.dtw");
    mar_error error{};
    stage = factory->create(factory, 0, &host.table, params.c_str(), &error);
    EXPECT_NE(stage, nullptr) << error.message;
  }
  ~live_stage() {
    if (stage) {
      stage->stop(stage);
      stage->destroy(stage);
    }
  }
  struct response {
    int status;
    nlohmann::json body;
  };
  response request(const std::string& method, const std::string& target, const std::string& body = "",
                   const std::string& name = "") {
    const auto* rest =
        static_cast<const mar_rest_extension*>(stage->get_extension(stage, MARIONETTE_EXT_REST));
    const std::string pattern = target.substr(0, target.find('?'));
    uint32_t route = rest->route_count;
    std::string path = target;
    for (uint32_t i = 0; i < rest->route_count; ++i)
      if (method == rest->routes[i].method && pattern == rest->routes[i].pattern) route = i;
    EXPECT_LT(route, rest->route_count) << method << " " << pattern;
    const char* names[] = {"name"};
    const char* values[] = {name.c_str()};
    mar_http_request r{method.c_str(),     path.c_str(),           body.data(), body.size(),
                       "application/json", name.empty() ? 0u : 1u, names,       values};
    response out{0, nullptr};
    mar_http_responder responder{&out, [](void* ctx, int status, const char*, const char* b, size_t n) {
                                   auto* o = static_cast<response*>(ctx);
                                   o->status = status;
                                   o->body = nlohmann::json::parse(std::string(b, n));
                                 }};
    rest->handle(stage, route, &r, &responder);
    return out;
  }
  // `first_flags` (MAR_MOTION_*) go with the first frame.
  void play(const std::vector<motion_frame>& frames, uint32_t first_flags = 0) {
    for (const auto& f : frames) {
      mar_motion_sample s{};
      s.flags = &f == &frames.front() ? first_flags : 0;
      s.t = f.t;
      s.imu.t = f.t;
      for (int k = 0; k < 3; ++k) {
        s.imu.accel[k] = f.accel[k];
        s.imu.gyro[k] = f.gyro[k];
        s.imu.mag[k] = f.mag[k];
        s.linear_accel[k] = f.linear_accel[k];
        s.euler[k] = f.euler[k];
      }
      s.imu.buttons = f.buttons;
      s.imu.pressed = f.pressed;
      s.imu.released = f.released;
      mar_message m{};
      m.type = MAR_MSG_MOTION;
      m.as.motion = &s;
      mar_error error{};
      ASSERT_EQ(stage->process(stage, &m, &error), MAR_OK) << error.message;
    }
  }
};

nlohmann::json samples_of(const std::vector<motion_frame>& frames) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& f : frames)
    out.push_back({{"t", f.t}, {"linear_accel", f.linear_accel}, {"gyro", f.gyro}, {"euler", f.euler}});
  return out;
}

nlohmann::json class_body(const std::string& name, int shape) {
  nlohmann::json ex = nlohmann::json::array();
  for (double gain : {0.9, 1.0, 1.1})
    ex.push_back({{"samples", samples_of(synthetic_gesture(shape, 1.2, gain))}});
  return {{"name", name}, {"examples", ex}};
}

std::string fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("marionette-recognizer-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace

TEST(RecognizerStage, TemplatesPersistAcrossARestart) {
  const std::string dir = fresh_dir("persist");
  {
    test_host host(dir);
    live_stage s(host);
    EXPECT_EQ(s.request("POST", "/api/templates", class_body("circle", 0).dump()).status, 201);
    EXPECT_EQ(s.request("POST", "/api/templates", class_body("shake", 1).dump()).status, 201);
  }
  test_host host(dir);
  live_stage s(host);
  const auto list = s.request("GET", "/api/templates");
  ASSERT_EQ(list.status, 200);
  ASSERT_EQ(list.body["templates"].size(), 2u);
  EXPECT_EQ(list.body["templates"][0]["name"], "circle");
  EXPECT_EQ(list.body["templates"][0]["examples"].size(), 3u);
  s.play(synthetic_gesture(1, 1.2, 1.05));
  ASSERT_FALSE(host.events.empty());
  EXPECT_EQ(host.events.back().kind, MAR_GESTURE_RECOGNIZED);
  EXPECT_EQ(host.events.back().name, "shake");
  // Deleting one class and restarting keeps the other.
  EXPECT_EQ(s.request("DELETE", "/api/templates/{name}", "", "circle").status, 200);
  test_host host2(dir);
  live_stage again(host2);
  const auto after = again.request("GET", "/api/templates");
  ASSERT_EQ(after.body["templates"].size(), 1u);
  EXPECT_EQ(after.body["templates"][0]["name"], "shake");
  std::filesystem::remove_all(dir);
}

// The file is rewritten from kept text after each edit, and a class retrained from the distances
// it had; what the file holds must be what the stage has, class by class, including examples
// replaced under the ids they had.
TEST(RecognizerStage, EveryEditIsOnDiskAsTheStageHasIt) {
  const std::string dir = fresh_dir("on-disk");
  test_host host(dir);
  live_stage s(host);
  const auto on_disk_as_served = [&](const char* after) {
    std::ifstream in(dir + "/templates.json");
    const auto file = nlohmann::json::parse(in);
    const auto list = s.request("GET", "/api/templates").body["templates"];
    ASSERT_EQ(file["classes"].size(), list.size()) << after;
    for (const auto& c : file["classes"])
      EXPECT_EQ(c, s.request("GET", "/api/templates/{name}", "", c["name"]).body) << after;
    // A stage started on the file trains every class from scratch: the edits' training, done in
    // steps from the distances it had, must agree with it.
    test_host fresh_host(dir);
    live_stage fresh(fresh_host);
    EXPECT_EQ(fresh.request("GET", "/api/templates").body["templates"], list) << after;
  };
  ASSERT_EQ(s.request("POST", "/api/templates", class_body("circle", 0).dump()).status, 201);
  ASSERT_EQ(s.request("POST", "/api/templates", class_body("shake", 1).dump()).status, 201);
  on_disk_as_served("two classes added");
  const nlohmann::json one{{"samples", samples_of(synthetic_gesture(0, 1.2, 0.95))}};
  ASSERT_EQ(s.request("POST", "/api/templates/{name}/examples", one.dump(), "circle").status, 201);
  on_disk_as_served("an example added");
  const auto ids = s.request("GET", "/api/templates/{name}", "", "circle").body["examples"];
  nlohmann::json replaced = nlohmann::json::array();
  for (int shape : {1, 2})  // two shapes: unlike the examples they replace, far apart
    replaced.push_back(
        {{"id", ids[replaced.size()]["id"]}, {"samples", samples_of(synthetic_gesture(shape, 1.2))}});
  ASSERT_EQ(s.request("PUT", "/api/templates/{name}", nlohmann::json{{"examples", replaced}}.dump(), "circle")
                .status,
            200);
  on_disk_as_served("examples replaced under their ids");
  ASSERT_EQ(s.request("DELETE", "/api/templates/{name}", "", "shake").status, 200);
  ASSERT_EQ(s.request("POST", "/api/templates", class_body("shake", 0).dump()).status, 201);
  on_disk_as_served("a class deleted and made again");
  const auto exported = s.request("GET", "/api/templates?export=1").body;
  ASSERT_EQ(s.request("POST", "/api/templates",
                      nlohmann::json{{"classes", exported["classes"]}, {"replace", true}}.dump())
                .status,
            201);
  on_disk_as_served("the set imported over itself");
  std::filesystem::remove_all(dir);
}

TEST(RecognizerStage, InitialTemplatesSeedAnEmptyDataDirOnlyOnce) {
  const std::string source = fresh_dir("seed-source");
  const std::string seed = source + "/export.json";
  {
    test_host host(source);
    live_stage s(host);
    ASSERT_EQ(s.request("POST", "/api/templates", class_body("shake", 1).dump()).status, 201);
    std::ofstream(seed) << s.request("GET", "/api/templates?export=1").body.dump();
  }
  const std::string dir = fresh_dir("seeded");
  const std::string params = nlohmann::json{{"initial_templates", seed}}.dump();
  {
    test_host host(dir);
    live_stage s(host, params);
    const auto list = s.request("GET", "/api/templates");
    ASSERT_EQ(list.body["templates"].size(), 1u);
    EXPECT_EQ(list.body["templates"][0]["name"], "shake");
    s.play(synthetic_gesture(1, 1.2, 1.05));
    ASSERT_FALSE(host.events.empty());
    EXPECT_EQ(host.events.back().kind, MAR_GESTURE_RECOGNIZED);
    EXPECT_EQ(host.events.back().name, "shake");
    EXPECT_EQ(s.request("DELETE", "/api/templates/{name}", "", "shake").status, 200);
  }
  {  // the deletion survives a restart: the seed is not applied over an existing store
    test_host host(dir);
    live_stage s(host, params);
    EXPECT_TRUE(s.request("GET", "/api/templates").body["templates"].empty());
  }
  const auto* factory = static_cast<const mar_stage_factory*>(
      recognizer_plugin_entry()->get_factory(MARIONETTE_STAGE_FACTORY_ID));
  test_host host(fresh_dir("seed-missing"));
  const std::string missing = nlohmann::json{{"initial_templates", source + "/none.json"}}.dump();
  mar_error error{};
  EXPECT_EQ(factory->create(factory, 0, &host.table, missing.c_str(), &error), nullptr);
  EXPECT_EQ(std::string(error.message), "initial_templates: " + source + "/none.json: no such file");
  std::filesystem::remove_all(source);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(host.dir);
}

TEST(RecognizerStage, RestErrorsSayWhy) {
  const std::string dir = fresh_dir("errors");
  test_host host(dir);
  live_stage s(host);
  auto r = s.request("POST", "/api/templates", "{not json");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.body["error"], "invalid JSON");
  r = s.request("POST", "/api/templates", "[1]");
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.body["error"], "body must be a JSON object");
  r = s.request("POST", "/api/templates", R"({"examples": []})");
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(r.body,
            nlohmann::json({{"error", "invalid template"}, {"detail", "name: is required (a string)"}}));
  r = s.request("POST", "/api/templates", R"({"name": "a b", "examples": []})");
  EXPECT_EQ(r.body["detail"], "name: must be 1 to 64 characters of A-Z a-z 0-9 . _ -");
  r = s.request("POST", "/api/templates", R"({"name": "wave", "examples": [{"samples": [{"t": 0}]}]})");
  EXPECT_EQ(r.status, 422);
  EXPECT_EQ(r.body["detail"], "examples[0].samples: needs at least 3 samples");
  r = s.request(
      "POST", "/api/templates",
      R"({"name": "wave", "examples": [{"samples": [{"t": 0, "gyro": [0,0,0]}, {"t": 1}, {"t": 2}]}]})");
  EXPECT_EQ(r.body["detail"], "examples[0].samples[0]: missing \"linear_accel\"");
  EXPECT_EQ(s.request("POST", "/api/templates", class_body("wave", 0).dump()).status, 201);
  r = s.request("POST", "/api/templates", class_body("wave", 0).dump());
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(r.body, nlohmann::json({{"error", "template exists"}, {"detail", "wave"}}));
  r = s.request("GET", "/api/templates/{name}", "", "nope");
  EXPECT_EQ(r.status, 404);
  EXPECT_EQ(r.body, nlohmann::json({{"error", "unknown template"}, {"detail", "nope"}}));
  EXPECT_EQ(s.request("DELETE", "/api/templates/{name}", "", "nope").status, 404);
  EXPECT_EQ(s.request("PUT", "/api/templates/{name}", R"({"threshold": -1})", "wave").body["detail"],
            "threshold: must be a number from 0 to 1e6, or null");
  r = s.request("POST", "/api/recordings/stop");
  EXPECT_EQ(r.status, 409);
  EXPECT_EQ(r.body["error"], "no recording in progress");
  r = s.request("POST", "/api/recordings", R"({"template": "wave", "mode": "later"})");
  EXPECT_EQ(r.body["detail"], "mode: must be \"next\" or \"manual\"");
  std::filesystem::remove_all(dir);
}

TEST(RecognizerStage, RecordingTheNextGestureAddsAnExampleAndNewClassesTakeEffectAtOnce) {
  const std::string dir = fresh_dir("record");
  test_host host(dir);
  live_stage s(host);
  ASSERT_EQ(s.request("POST", "/api/templates", class_body("circle", 0).dump()).status, 201);
  ASSERT_EQ(s.request("POST", "/api/recordings", R"({"template": "twist"})").status, 202);
  s.play(synthetic_gesture(2, 1.2, 1.0));
  auto r = s.request("GET", "/api/templates/{name}", "", "twist");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body["examples"].size(), 1u);
  // Two more examples over REST, then the class is live.
  for (double gain : {0.95, 1.08}) {
    nlohmann::json ex{{"samples", samples_of(synthetic_gesture(2, 1.2, gain))}};
    ASSERT_EQ(s.request("POST", "/api/templates/{name}/examples", ex.dump(), "twist").status, 201);
  }
  host.events.clear();
  s.play(synthetic_gesture(2, 1.2, 1.03));
  ASSERT_FALSE(host.events.empty());
  EXPECT_EQ(host.events.back().kind, MAR_GESTURE_RECOGNIZED);
  EXPECT_EQ(host.events.back().name, "twist");
  // Export, then import into a fresh stage.
  const auto exported = s.request("GET", "/api/templates?export=1");
  test_host other_host(fresh_dir("import"));
  live_stage other(other_host);
  r = other.request("POST", "/api/templates", exported.body.dump());
  EXPECT_EQ(r.status, 201);
  EXPECT_EQ(r.body["classes"], 2);
  EXPECT_EQ(other.request("POST", "/api/templates", exported.body.dump()).status, 409);
  std::filesystem::remove_all(dir);
  std::filesystem::remove_all(other_host.dir);
}

// A gesture in progress when the stream starts again (a replay's next pass) ends with the last
// sample before the jump, instead of taking in what comes after it.
TEST(RecognizerStage, ADiscontinuityEndsTheGestureInProgress) {
  const auto kinds_after = [](uint32_t flags) {
    const std::string dir = fresh_dir("discontinuity");
    test_host host(dir);
    live_stage s(host);
    EXPECT_EQ(s.request("POST", "/api/templates", class_body("circle", 0).dump()).status, 201);
    const auto gesture = synthetic_gesture(0, 1.2);
    const long cut = long(gesture.size() * 6 / 10);
    s.play(std::vector<motion_frame>(gesture.begin(), gesture.begin() + cut));
    std::vector<mar_gesture_kind> before;
    for (const auto& e : host.events) before.push_back(e.kind);
    EXPECT_NE(std::find(before.begin(), before.end(), MAR_GESTURE_START), before.end());
    EXPECT_EQ(std::find(before.begin(), before.end(), MAR_GESTURE_END), before.end());
    host.events.clear();
    motion_frame rest = gesture.back();  // still, at the next sample's time
    rest.t = gesture[size_t(cut)].t;
    s.play({rest}, flags);
    std::vector<mar_gesture_kind> kinds;
    for (const auto& e : host.events) kinds.push_back(e.kind);
    std::filesystem::remove_all(dir);
    return kinds;
  };
  const auto ended = kinds_after(MAR_MOTION_DISCONTINUITY);
  ASSERT_GE(ended.size(), 2u);
  EXPECT_EQ(ended[0], MAR_GESTURE_END);
  EXPECT_TRUE(ended[1] == MAR_GESTURE_RECOGNIZED || ended[1] == MAR_GESTURE_REJECTED);
  // Without the flag one sample later is part of the same gesture: nothing ends yet.
  const auto going_on = kinds_after(0);
  EXPECT_EQ(std::find(going_on.begin(), going_on.end(), MAR_GESTURE_END), going_on.end());
}

TEST(RecognizerStage, BadParamsNameTheField) {
  test_host host(fresh_dir("params"));
  const auto* factory = static_cast<const mar_stage_factory*>(
      recognizer_plugin_entry()->get_factory(MARIONETTE_STAGE_FACTORY_ID));
  mar_error error{};
  EXPECT_EQ(factory->create(factory, 0, &host.table, R"({"segmentation": {"min_duration": 20}})", &error),
            nullptr);
  EXPECT_EQ(error.code, MAR_BAD_PARAMS);
  EXPECT_STREQ(error.message, "segmentation.min_duration: must be below max_duration");
  error = {};
  EXPECT_EQ(factory->create(factory, 0, &host.table, R"({"training": {"recent_examples": -1}})", &error),
            nullptr);
  EXPECT_STREQ(error.message, "training.recent_examples: must be an integer from 0 to 100");
  error = {};
  EXPECT_EQ(factory->create(factory, 0, &host.table, R"({"training": {"adoption_ratio": 1.5}})", &error),
            nullptr);
  EXPECT_STREQ(error.message, "training.adoption_ratio: out of range");
  std::filesystem::remove_all(host.dir);
}

// With template adaptation (on by default), each recognition joins its class as a recent example,
// the oldest goes beyond the count kept, the user's examples stay, and all of it is in the store.
TEST(RecognizerStage, AdaptationKeepsTheLatestRecognitionsInTheStore) {
  const std::string dir = fresh_dir("adapt");
  const std::string params = R"({"training": {"recent_examples": 2}})";
  {
    test_host host(dir);
    live_stage s(host, params);
    ASSERT_EQ(s.request("POST", "/api/templates", class_body("circle", 0).dump()).status, 201);
    ASSERT_EQ(s.request("POST", "/api/templates", class_body("shake", 1).dump()).status, 201);
    double t0 = 0.0;
    for (double gain : {1.02, 0.98, 1.04}) {
      const auto gesture = synthetic_gesture(1, 1.2, gain, t0);
      s.play(gesture);
      t0 = gesture.back().t + 0.01;
      ASSERT_FALSE(host.events.empty());
      EXPECT_EQ(host.events.back().kind, MAR_GESTURE_RECOGNIZED) << gain;
      EXPECT_EQ(host.events.back().name, "shake");
    }
    const auto shake = s.request("GET", "/api/templates/{name}", "", "shake").body;
    EXPECT_EQ(shake["example_count"], 5);
    EXPECT_EQ(shake["adapted_examples"].size(), 2u);
    const auto circle = s.request("GET", "/api/templates/{name}", "", "circle").body;
    EXPECT_EQ(circle["example_count"], 3) << "only the recognized class learns";
  }
  test_host host(dir);
  live_stage s(host, params);
  const auto shake = s.request("GET", "/api/templates/{name}", "", "shake").body;
  ASSERT_EQ(shake["examples"].size(), 5u);
  int adapted = 0;
  for (const auto& e : shake["examples"]) adapted += e.value("adapted", false) ? 1 : 0;
  EXPECT_EQ(adapted, 2);
  // Turned off: the stage starts without the recent recognitions, stores that, and adds none.
  {
    test_host off_host(dir);
    live_stage off(off_host, R"({"training": {"recent_examples": 0}})");
    off.play(synthetic_gesture(1, 1.2, 1.02));
    const auto after = off.request("GET", "/api/templates/{name}", "", "shake").body;
    EXPECT_EQ(after["example_count"], 3);
    EXPECT_TRUE(after["adapted_examples"].empty());
  }
  test_host again_host(dir);
  live_stage again(again_host, params);
  EXPECT_EQ(again.request("GET", "/api/templates/{name}", "", "shake").body["example_count"], 3);
  std::filesystem::remove_all(dir);
}

// An example posted without an id gets one its class does not hold, also when the client named
// earlier examples the way the stage names its own.
TEST(RecognizerStage, AnExampleWithoutAnIdGetsOneItsClassDoesNotHold) {
  test_host host(fresh_dir("ids"));
  live_stage s(host);
  auto body = class_body("circle", 0);
  body["examples"][0]["id"] = "e1";
  body["examples"][1]["id"] = "e2";
  ASSERT_EQ(s.request("POST", "/api/templates", body.dump()).status, 201);
  const nlohmann::json one{{"samples", samples_of(synthetic_gesture(0, 1.2, 0.95))}};
  const auto added = s.request("POST", "/api/templates/{name}/examples", one.dump(), "circle");
  ASSERT_EQ(added.status, 201) << added.body.dump();
  const auto ids = s.request("GET", "/api/templates/{name}", "", "circle").body;
  std::set<std::string> unique;
  for (const auto& e : ids["examples"]) unique.insert(e["id"].get<std::string>());
  EXPECT_EQ(unique.size(), 4u) << ids["examples"].dump();
  std::filesystem::remove_all(host.dir);
}
