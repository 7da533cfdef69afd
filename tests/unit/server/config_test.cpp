#include "config/config.hpp"

#include <gtest/gtest.h>

#include <fstream>

using marionette::config::config_error;
using marionette::config::load;
using marionette::config::parse;
using nlohmann::json;

namespace {

std::string error_of(const std::string& text) {
  try {
    parse(json::parse(text), "config/test.json");
  } catch (const config_error& e) {
    return e.what();
  }
  return "ok";
}

}  // namespace

TEST(Config, DefaultsMatchTheDocumentedContract) {
  const auto cfg = parse(json::object(), "x.json");
  EXPECT_EQ(cfg.server.bind, "127.0.0.1");
  EXPECT_EQ(cfg.server.port, 8080);
  EXPECT_FALSE(cfg.server.api_token);
  // Relative to the config file's folder, as every path in it.
  EXPECT_EQ(cfg.server.data_dir, std::filesystem::current_path() / "var");
  EXPECT_TRUE(cfg.server.web_root.empty());  // the viewer installed with the daemon
  EXPECT_EQ(cfg.server.max_body_bytes, 1024u * 1024u);
  EXPECT_EQ(cfg.server.max_header_bytes, 8u * 1024u);
  EXPECT_TRUE(cfg.plugin_dirs.empty());  // the daemon's own modules are always searched
  EXPECT_TRUE(cfg.plugin_overrides.empty());
  ASSERT_EQ(cfg.pipelines.size(), 1u);
  EXPECT_EQ(cfg.pipelines[0].name, "default");
  EXPECT_TRUE(cfg.pipelines[0].stages.empty());
}

TEST(Config, ReadsStagesInOrder) {
  const auto cfg = parse(json::parse(R"({"pipeline": [
      {"id": "sensor", "stage": "sensor.tcp", "params": {"listen": "127.0.0.1:9000"}},
      {"id": "fusion", "stage": "fusion.complementary", "required": false}]})"),
                         "x.json");
  ASSERT_EQ(cfg.pipelines[0].stages.size(), 2u);
  EXPECT_EQ(cfg.pipelines[0].stages[0].stage, "sensor.tcp");
  EXPECT_EQ(cfg.pipelines[0].stages[0].params["listen"], "127.0.0.1:9000");
  EXPECT_EQ(cfg.pipelines[0].stages[0].path, "pipeline[0]");
  EXPECT_EQ(cfg.pipelines[0].stages[1].params, json::object());
  EXPECT_FALSE(cfg.pipelines[0].stages[1].required);
}

TEST(Config, EachKindOfBadConfigHasItsExactMessage) {
  EXPECT_EQ(error_of(R"({"sever": {}})"), "config/test.json: sever: unknown field");
  EXPECT_EQ(error_of(R"({"server": {"port": "8080"}})"),
            "config/test.json: server.port: expected integer, got string");
  EXPECT_EQ(error_of(R"({"server": {"port": 70000}})"),
            "config/test.json: server.port: must be <= 65535, got 70000");
  EXPECT_EQ(error_of(R"({"server": {"api_token": "short"}})"),
            "config/test.json: server.api_token: must be at least 8 characters long");
  EXPECT_EQ(error_of(R"({"server": {"websocket": {"stall_timeout": 0}}})"),
            "config/test.json: server.websocket.stall_timeout: must be > 0, got 0");
  EXPECT_EQ(error_of(R"({"plugin_dirs": "build/plugins"})"),
            "config/test.json: plugin_dirs: expected array, got string");
  EXPECT_EQ(error_of(R"({"pipeline": [{"stage": "sensor.tcp"}]})"),
            "config/test.json: pipeline[0].id: is required");
  EXPECT_EQ(error_of(R"({"pipeline": [{"id": "s", "stage": "Sensor TCP"}]})"),
            "config/test.json: pipeline[0].stage: \"Sensor TCP\" does not match the pattern "
            "\"^[a-z0-9_]+(\\\\.[a-z0-9_]+)+$\"");
  EXPECT_EQ(error_of(R"({"pipeline": [{"id": "s", "stage": "a.b", "parms": {}}]})"),
            "config/test.json: pipeline[0].parms: unknown field");
  EXPECT_EQ(error_of(R"({"pipeline": [{"id": "..", "stage": "a.b"}]})"),
            "config/test.json: pipeline[0].id: \"..\" is a path segment, not a name");
  EXPECT_EQ(error_of(R"({"pipelines": [{"name": ".", "stages": []}]})"),
            "config/test.json: pipelines[0].name: \".\" is a path segment, not a name");
  EXPECT_EQ(error_of(R"({"pipeline": [{"id": "s", "stage": "a.b"}, {"id": "s", "stage": "c.d"}]})"),
            "config/test.json: pipeline[1].id: duplicate stage id \"s\"");
  EXPECT_EQ(error_of(R"({"pipeline": [], "pipelines": [{"name": "a", "stages": []}]})"),
            "config/test.json: pipelines: give either \"pipeline\" or \"pipelines\", not both");
  EXPECT_EQ(error_of(R"({"pipelines": [{"name": "a", "stages": []}, {"name": "a", "stages": []}]})"),
            "config/test.json: pipelines[1].name: duplicate pipeline name \"a\"");
  EXPECT_EQ(error_of(R"({"pipelines": [{"name": "a", "stages": [{"id": 1, "stage": "a.b"}]}]})"),
            "config/test.json: pipelines[0].stages[0].id: expected string, got integer");
}

// A config copied elsewhere keeps naming the files beside it, whatever the daemon's working folder.
TEST(Config, RelativePathsAreTheConfigFilesFolders) {
  const auto cfg = parse(json::parse(R"({"server": {"data_dir": "state", "web_root": "../web"},
      "plugin_dirs": ["mods", "/opt/mods"]})"),
                         "/etc/marionette/main.json");
  EXPECT_EQ(cfg.server.data_dir, "/etc/marionette/state");
  EXPECT_EQ(cfg.server.web_root, "/etc/web");
  ASSERT_EQ(cfg.plugin_dirs.size(), 2u);
  EXPECT_EQ(cfg.plugin_dirs[0], "/etc/marionette/mods");
  EXPECT_EQ(cfg.plugin_dirs[1], "/opt/mods");
  // An in-memory config has no folder: its paths stay as written.
  EXPECT_EQ(parse(json::parse(R"({"server": {"data_dir": "state"}})"), "").server.data_dir, "state");
}

// "inputs" may name only earlier stages of the same pipeline, each once.
TEST(Config, InputsNameEarlierStagesOnly) {
  const auto cfg = parse(json::parse(R"({"pipeline": [
      {"id": "a", "stage": "x.y"}, {"id": "b", "stage": "x.y", "inputs": ["a"]}, {"id": "c", "stage": "x.y", "inputs": []}]})"),
                         "x.json");
  EXPECT_FALSE(cfg.pipelines[0].stages[0].inputs);
  EXPECT_EQ(cfg.pipelines[0].stages[1].inputs, std::vector<std::string>{"a"});
  EXPECT_EQ(cfg.pipelines[0].stages[2].inputs, std::vector<std::string>{});
  EXPECT_EQ(
      error_of(
          R"({"pipeline": [{"id": "a", "stage": "x.y", "inputs": ["b"]}, {"id": "b", "stage": "x.y"}]})"),
      "config/test.json: pipeline[0].inputs[0]: \"b\" is not an earlier stage of this pipeline (it is the "
      "first stage)");
  EXPECT_EQ(
      error_of(R"({"pipeline": [{"id": "a", "stage": "x.y"}, {"id": "b", "stage": "x.y"},
                                      {"id": "c", "stage": "x.y", "inputs": ["a", "smooth"]}]})"),
      "config/test.json: pipeline[2].inputs[1]: \"smooth\" is not an earlier stage of this pipeline (the "
      "stages before it: a, b)");
  EXPECT_EQ(error_of(R"({"pipeline": [{"id": "a", "stage": "x.y", "inputs": ["a"]}]})"),
            "config/test.json: pipeline[0].inputs[0]: \"a\" is this stage itself");
  EXPECT_EQ(
      error_of(
          R"({"pipeline": [{"id": "a", "stage": "x.y"}, {"id": "b", "stage": "x.y", "inputs": ["a", "a"]}]})"),
      "config/test.json: pipeline[1].inputs[1]: \"a\" is listed twice");
  EXPECT_EQ(error_of(R"({"pipeline": [{"id": "a", "stage": "x.y", "inputs": "b"}]})"),
            "config/test.json: pipeline[0].inputs: expected array, got string");
}

TEST(Config, InvalidJsonNamesTheFileAndLine) {
  const std::string file = ::testing::TempDir() + "marionette_bad_config.json";
  {
    std::ofstream out(file);
    out << "{\n  \"server\": {\n    \"port\": 8080,\n  }\n}\n";
  }
  try {
    load(file);
    FAIL() << "expected an error";
  } catch (const config_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(file + ": line 4: invalid JSON: ", 0), 0u) << what;
  }
}

TEST(Config, MissingFileIsNamed) {
  try {
    load("/nonexistent/marionette.json");
    FAIL() << "expected an error";
  } catch (const config_error& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/marionette.json: cannot open the config file");
  }
}

TEST(Config, ShippedConfigsAreValid) {
  for (const char* name : {"config/default.json"}) {
    EXPECT_NO_THROW(load(std::string(MARIONETTE_SOURCE_DIR) + "/" + name)) << name;
  }
}
