// What a third-party stage developer relies on, against the real daemon: explicit wiring, relative
// paths in a copied config, each stage instance's own routes and their place in the served
// OpenAPI document, the refusal of a module named like a shipped stage, and `marionette inspect`.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string repo_dir = MARIONETTE_SOURCE_DIR;
const std::string build_dir = MARIONETTE_BINARY_DIR;

const json* sdk_stage_of(const json& pipeline, const std::string& id) {
  for (const auto& s : pipeline["stages"])
    if (s["id"] == id) return &s;
  return nullptr;
}

// Polls GET /api/pipeline until `done` holds (or 10 s pass); returns the last answer.
template <class Done>
json sdk_pipeline_when(uint16_t port, const std::string& name, Done done) {
  json p;
  for (int i = 0; i < 200; ++i) {
    p = http_get(port, "/api/pipeline?name=" + name).json();
    if (done(p)) break;
    std::this_thread::sleep_for(50ms);
  }
  return p;
}

}  // namespace

// A filter named as its successors' only input replaces what they get instead of doubling it.
TEST(PluginSdk, AStageWithInputsGetsEachSampleOnceAndTheGraphIsShown) {
  daemon_process d(test_config(json::array(
      {{{"id", "sensor"}, {"stage", "test.source"}, {"params", {{"count", 40}, {"rate_hz", 400}}}},
       {{"id", "fusion"}, {"stage", "fusion.complementary"}},
       {{"id", "poser"}, {"stage", "test.poser"}, {"inputs", {"fusion"}}}})));
  const json p = sdk_pipeline_when(d.port(), "default", [](const json& p) {
    return (*sdk_stage_of(p, "poser"))["counters"]["received"] == 40;
  });
  EXPECT_EQ((*sdk_stage_of(p, "fusion"))["counters"]["emitted"], 40);
  EXPECT_EQ((*sdk_stage_of(p, "poser"))["counters"]["received"],
            40);  // motion only: not the 40 raw samples too
  EXPECT_EQ((*sdk_stage_of(p, "poser"))["inputs"], json::array({"fusion"}));
  EXPECT_EQ(p["edges"], json::parse(R"([{"from": "sensor", "to": "fusion", "types": ["imu"]},
                                        {"from": "fusion", "to": "poser", "types": ["motion"]}])"));
}

TEST(PluginSdk, WiringThatCannotWorkStopsStartUpNamingTheField) {
  daemon_process ok(test_config(json::array()));  // for a temp dir
  const auto path = ok.dir() / "wiring.json";
  std::ofstream(path) << test_config(json::array({{{"id", "sensor"}, {"stage", "test.source"}},
                                                  {{"id", "recognizer"},
                                                   {"stage", "recognizer.dtw"},
                                                   {"inputs", {"sensor"}}}}))
                             .dump();
  auto r = run_marionette({"serve", "--config", path.string(), "--port", "0"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path.string() + ": pipeline[1].inputs: sensor emits [\"imu\"] and recognizer.dtw "
                                       "accepts [\"motion\"]: it would receive nothing"),
            std::string::npos)
      << r.err;
  std::ofstream(path) << test_config(
                             json::array({{{"id", "sensor"}, {"stage", "test.source"}, {"inputs", {"later"}}},
                                          {{"id", "later"}, {"stage", "test.poser"}}}))
                             .dump();
  r = run_marionette({"serve", "--config", path.string(), "--port", "0"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path.string() + ": pipeline[0].inputs[0]: \"later\" is not an earlier stage of this "
                                       "pipeline (it is the first stage)"),
            std::string::npos)
      << r.err;
}

// The daemon runs from the source tree; the config sits in a temp folder and names the recording
// relative to itself.
TEST(PluginSdk, RelativePathsInAConfigAreItsOwnFolders) {
  const fs::path recording = fs::path(repo_dir) / "data" / "demo" / "digits-replay.csv";
  // daemon_process writes the config one level below the temp root.
  const fs::path from_config = fs::relative(
      recording, fs::path(std::getenv("TMPDIR") && *std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") /
                     "any-config-folder");
  ASSERT_EQ(from_config.string().rfind("..", 0), 0u);
  daemon_process d(
      test_config(json::array({{{"id", "sensor"},
                                {"stage", "sensor.replay"},
                                {"params", {{"file", from_config.string()}, {"rate", "max"}}}}})));
  const json p = sdk_pipeline_when(d.port(), "default", [](const json& p) {
    return (*sdk_stage_of(p, "sensor"))["counters"]["emitted"].get<uint64_t>() > 0;
  });
  const json& sensor = *sdk_stage_of(p, "sensor");
  EXPECT_EQ(fs::path(sensor["params"]["file"].get<std::string>()), fs::weakly_canonical(recording));
  EXPECT_GT(sensor["counters"]["emitted"].get<uint64_t>(), 0u);
}

// Two pipelines, each with its own test.poser: the short pattern is the first one's, and each
// instance answers under its own prefix; the served document lists both, with the module's own
// description where it gave one and a generated entry where it did not.
TEST(PluginSdk, EachStageInstanceHasItsOwnRoutesInTheServedDocument) {
  json cfg = test_config(json::array());
  cfg.erase("pipeline");
  const json poser = {{"id", "poser"}, {"stage", "test.poser"}};
  cfg["pipelines"] = json::array({{{"name", "a"},
                                   {"stages", json::array({{{"id", "sensor"},
                                                            {"stage", "test.source"},
                                                            {"params", {{"count", 3}, {"rate_hz", 300}}}},
                                                           poser})}},
                                  {{"name", "b"}, {"stages", json::array({poser})}}});
  daemon_process d(cfg);
  sdk_pipeline_when(d.port(), "a",
                    [](const json& p) { return (*sdk_stage_of(p, "poser"))["counters"]["received"] == 3; });
  EXPECT_EQ(http_get(d.port(), "/api/test/state").json()["samples"], 3);
  EXPECT_EQ(http_get(d.port(), "/api/pipelines/a/stages/poser/test/state").json()["samples"], 3);
  EXPECT_EQ(http_get(d.port(), "/api/pipelines/b/stages/poser/test/state").json()["samples"], 0);
  EXPECT_EQ(http_get(d.port(), "/api/pipelines/c/stages/poser/test/state").status, 404u);
  const auto echo = http_request(d.port(), "POST", "/api/pipelines/b/stages/poser/test/echo/x", R"({"k": 1})",
                                 {{"Content-Type", "application/json"}});
  EXPECT_EQ(echo.status, 201u);
  // An instance's prefixed routes keep every rule of the plain ones against hostile callers.
  const std::string echo_target = "/api/pipelines/b/stages/poser/test/echo/x";
  EXPECT_EQ(http_request(d.port(), "POST", echo_target, R"({"k": 1})",
                         {{"Content-Type", "application/json"}, {"Origin", "http://evil.example"}})
                .status,
            403u);
  EXPECT_EQ(http_request(d.port(), "POST", echo_target, R"({"k": 1})",
                         {{"Content-Type", "application/json"}, {"Host", "evil.example"}})
                .status,
            403u);
  EXPECT_EQ(http_request(d.port(), "POST", echo_target, "k=1", {{"Content-Type", "text/plain"}}).status,
            415u);
  EXPECT_EQ(http_request(d.port(), "POST", echo_target, std::string(200, '[') + std::string(200, ']'),
                         {{"Content-Type", "application/json"}})
                .status,
            400u);

  std::map<std::string, std::string> owner;
  const json routes = http_get(d.port(), "/api/routes").json();  // kept: the loop must not dangle
  for (const auto& r : routes["routes"])
    owner[r["method"].get<std::string>() + " " + r["pattern"].get<std::string>()] =
        r["stage"].is_null() ? "" : r["stage"].get<std::string>();
  EXPECT_EQ(owner["GET /api/test/state"], "a/poser");
  EXPECT_EQ(owner["GET /api/pipelines/b/stages/poser/test/state"], "b/poser");
  EXPECT_EQ(owner["GET /api/health"], "");

  const std::string doc = http_get(d.port(), "/api/openapi.yaml").body;
  for (const char* path : {"/api/test/state:", "/api/pipelines/a/stages/poser/test/state:",
                           "/api/pipelines/b/stages/poser/test/echo/{name}:", "/api/test/slow:"})
    EXPECT_NE(doc.find(path), std::string::npos) << path;
  EXPECT_NE(doc.find("What the poser has seen"), std::string::npos);  // the module's own words
  EXPECT_NE(doc.find("getTestState.b.poser"), std::string::npos);     // operationIds stay unique
  EXPECT_NE(doc.find("POST /api/test/slow of test.poser (its module does not describe it)"),
            std::string::npos);
}

TEST(PluginSdk, AModuleNamedLikeAShippedStageIsRefusedUnlessTheConfigOverridesIt) {
  json cfg =
      test_config(json::array({{{"id", "sensor"}, {"stage", "test.source"}, {"params", {{"count", 5}}}},
                               {{"id", "fusion"}, {"stage", "fusion.complementary"}}}));
  cfg["plugin_dirs"].push_back(build_dir + "/tests/shadow-plugins");
  const auto module_of_fusion = [](const json& plugins) {
    for (const auto& s : plugins["configured"])
      if (s["id"] == "fusion") return fs::path(s["module"].get<std::string>()).filename().string();
    return std::string();
  };
  {
    daemon_process d(cfg);
    const json plugins = http_get(d.port(), "/api/plugins").json();
    EXPECT_EQ(module_of_fusion(plugins), "marionette_fusion.so");
    bool refused = false;
    for (const auto& s : plugins["stages"])
      if (s["id"] == "fusion.complementary" &&
          s["module"].get<std::string>().find("shadow_fusion.so") != std::string::npos) {
        refused = true;
        EXPECT_EQ(s["status"], "duplicate");
        EXPECT_NE(s["reason"].get<std::string>().find(
                      "give yours a vendor-prefixed id (e.g. org.example.complementary)"),
                  std::string::npos);
      }
    EXPECT_TRUE(refused);
  }
  cfg["plugin_overrides"] = {"fusion.complementary"};
  daemon_process d(cfg);
  const json plugins = http_get(d.port(), "/api/plugins").json();
  EXPECT_EQ(module_of_fusion(plugins), "shadow_fusion.so");
  for (const auto& s : plugins["stages"])
    if (s["id"] == "fusion.complementary" &&
        s["module"].get<std::string>().find("marionette_fusion.so") != std::string::npos)
      EXPECT_EQ(s["status"], "overridden");
}

// gst-inspect for stage modules: what it offers, and whether params would start it.
TEST(PluginSdk, InspectDescribesAModuleAndChecksParamsWithoutADaemon) {
  const std::string module = build_dir + "/tests/plugins/marionette_test_stages.so";
  auto r = run_marionette({"inspect", module});
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* line : {"module marionette-test-stages 1.0.0", "stage test.poser 1.0.0 (synthesizer)",
                           "accepts: imu, motion", "emits:   gesture, pose", "GET    /api/test/state",
                           "POST   /api/test/slow  (writes)", "gesture_every        \"integer\" = 0"})
    EXPECT_NE(r.out.find(line), std::string::npos) << line << "\n" << r.out;

  r = run_marionette({"inspect", module, "--stage", "test.poser", "--params", R"({"gesture_every": -1})"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("params refused: params.gesture_every: must be >= 0, got -1"), std::string::npos)
      << r.out;
  // The stage's own check, beyond the schema, runs too.
  r = run_marionette({"inspect", module, "--stage", "test.failing", "--params", R"({"fail_in": "create"})"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("params refused: params.fail_in: asked to fail in create"), std::string::npos)
      << r.out;
  r = run_marionette(
      {"inspect", module, "--stage", "test.poser", "--params", R"({"gesture_every": 5})", "--json"});
  EXPECT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["params_check"]["valid"], true);
  EXPECT_EQ(j["params_check"]["params"]["gesture_every"], 5);
  EXPECT_EQ(j["stages"][0]["routes"].size(), 3u);

  r = run_marionette({"inspect", module, "--params", "{}"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--params needs --stage ID"), std::string::npos) << r.err;
  r = run_marionette({"inspect", build_dir + "/tests/broken-plugins/broken_other_major.so"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("status: incompatible_abi"), std::string::npos) << r.out;
}
