// Runtime pipeline edits against the real daemon and its real modules: the demo replay switched to
// sensor.tcp and back while the stream runs, bad edits refused with nothing changed, the overlay
// surviving a restart, and a sensor that cannot start putting the old one back.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/write.hpp>
#include <fstream>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
namespace fs = std::filesystem;

namespace pipeline_edit_test {

const std::string source_dir = MARIONETTE_SOURCE_DIR;

// The demo's chain: the replay of the shared digits, fusion, recognizer with the demo templates,
// and the synthesizer.
json demo_chain() {
  return plugin_config(json::array({
      {{"id", "sensor"},
       {"stage", "sensor.replay"},
       {"params", {{"file", demo_replay_path()}, {"loop", true}, {"rate", "realtime"}}}},
      {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
      {{"id", "recognizer"},
       {"stage", "recognizer.dtw"},
       {"params", {{"initial_templates", source_dir + "/data/demo/templates.json"}}}},
      {{"id", "synthesizer"},
       {"stage", "synthesizer.ica"},
       {"params", {{"clips_dir", source_dir + "/data/clips"}}}},
  }));
}

const std::map<std::string, std::string> json_body{{"Content-Type", "application/json"}};

http_result put_stage(uint16_t port, const std::string& id, const json& body) {
  return http_request(port, "PUT", "/api/pipeline/stages/" + id, body.dump(), json_body);
}

// The next pose's seq on /ws, or -1 when none comes within 3 s.
long next_pose_seq(ws_client& ws) {
  const auto m = read_until(ws, 3000ms, [](const json& j) { return j.value("type", "") == "pose"; });
  return m ? (*m)["seq"].get<long>() : -1;
}

daemon_options data_options(const fs::path& data) {
  daemon_options o;
  o.data_dir = data;
  return o;
}

std::string still_line(double t) {
  char line[120];
  std::snprintf(line, sizeof line, "%.3f,0.01,-0.02,0.03,0.1,0.2,9.8,20,0,-40,0\n", t);
  return line;
}

}  // namespace pipeline_edit_test

using namespace pipeline_edit_test;

TEST(PipelineEdit, TheDemoSwitchesToTcpAndBackWhileTheStreamRuns) {
  daemon_process d(demo_chain());
  ws_client ws(d.port(), "/ws");
  const long before = next_pose_seq(ws);
  ASSERT_GE(before, 0);
  const size_t templates = http_get(d.port(), "/api/templates").json()["templates"].size();
  ASSERT_GT(templates, 0u);
  ASSERT_TRUE(
      eventually([&] { return stage_value(pipeline_stage(d.port(), "recognizer"), "received") > 50; }));
  const double recognizer_had = stage_value(pipeline_stage(d.port(), "recognizer"), "received");

  const http_result r =
      put_stage(d.port(), "sensor",
                {{"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}});
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.json()["stage"]["stage"], "sensor.tcp");
  EXPECT_EQ(r.json()["stage"]["sources"]["source"], "overlay");
  EXPECT_EQ(r.json()["stage"]["sources"]["params"]["listen"], "overlay");
  EXPECT_EQ(r.json()["stage"]["sources"]["params"]["timeout_s"], "default");
  EXPECT_EQ(r.json()["stage"]["sources"]["file"]["stage"], "sensor.replay");

  // Samples over TCP now reach the fusion; the other stages kept their state.
  asio::io_context io;
  tcp::socket sensor(io);
  sensor.connect({asio::ip::make_address("127.0.0.1"), logged_sensor_port(d)});
  std::string lines;
  for (int i = 0; i < 50; ++i) lines += still_line(i * 0.01);
  asio::write(sensor, asio::buffer(lines));
  EXPECT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "emitted") == 50; }));
  // The sensor counts a sample when it emits it; the recognizer when the pipeline delivers it.
  EXPECT_TRUE(eventually([&] {
    return stage_value(pipeline_stage(d.port(), "recognizer"), "received") >= recognizer_had + 50;
  }));
  EXPECT_EQ(http_get(d.port(), "/api/templates").json()["templates"].size(), templates);
  // The stream never closed: the same client still gets poses, later ones.
  const long during = next_pose_seq(ws);
  EXPECT_GT(during, before);
  sensor.close();

  const http_result back = http_request(d.port(), "DELETE", "/api/pipeline/stages/sensor/overlay");
  ASSERT_EQ(back.status, 200u) << back.body;
  EXPECT_EQ(back.json()["stage"]["stage"], "sensor.replay");
  EXPECT_EQ(back.json()["stage"]["sources"]["source"], "file");
  EXPECT_EQ(back.json()["stage"]["sources"]["params"]["file"], "file");
  EXPECT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "emitted") > 20; }));
  EXPECT_GT(next_pose_seq(ws), during);
  EXPECT_EQ(http_get(d.port(), "/api/pipeline/overlay").json()["pipelines"], json::object());
  // Nothing left to undo.
  EXPECT_EQ(http_request(d.port(), "DELETE", "/api/pipeline/stages/sensor/overlay").status, 404u);
}

TEST(PipelineEdit, ABadEditIsRefusedWithItsReasonAndChangesNothing) {
  daemon_process d(demo_chain());
  const auto overlay_file = d.dir() / "data" / "overlay.json";
  const auto refused = [&](const http_result& r, unsigned status, const std::string& error) {
    EXPECT_EQ(r.status, status) << r.body;
    EXPECT_EQ(r.json()["error"], error) << r.body;
    EXPECT_EQ(pipeline_stage(d.port(), "sensor")["stage"], "sensor.replay");
    EXPECT_FALSE(fs::exists(overlay_file));
  };
  http_result r =
      put_stage(d.port(), "sensor",
                {{"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:0"}, {"format", "cvs"}}}});
  refused(r, 422, "invalid params");
  EXPECT_EQ(r.json()["detail"]["field"], "params.format");
  EXPECT_EQ(r.json()["detail"]["reason"], "must be one of \"csv\", \"json\", \"binary\", got \"cvs\"");
  // A value the stage itself refuses, past its schema, is named the same way.
  r = put_stage(d.port(), "sensor", {{"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:99999"}}}});
  refused(r, 422, "invalid params");
  EXPECT_EQ(r.json()["detail"]["field"], "params.listen") << r.body;
  r = put_stage(d.port(), "sensor",
                {{"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:0"}, {"baud", 9600}}}});
  refused(r, 422, "invalid params");
  EXPECT_EQ(r.json()["detail"]["field"], "params.baud");
  refused(put_stage(d.port(), "sensor", {{"stage", "sensor.nothing"}, {"params", json::object()}}), 422,
          "unknown stage type");
  refused(put_stage(d.port(), "sensor", {{"stage", "fusion.complementary"}, {"params", json::object()}}), 409,
          "wrong kind of stage");
  refused(put_stage(d.port(), "sensor", {{"stage", "sensor.tcp"}}), 400, "invalid edit");
  refused(put_stage(d.port(), "sensor", {{"stage", "sensor.tcp"}, {"params", json::object()}, {"extra", 1}}),
          400, "invalid edit");
  refused(http_request(d.port(), "PUT", "/api/pipeline/stages/sensor", "{\"params\": {", json_body), 400,
          "invalid JSON");
  EXPECT_EQ(put_stage(d.port(), "nosuch", {{"params", json::object()}}).status, 404u);
  EXPECT_EQ(http_request(d.port(), "PUT", "/api/pipeline/stages/sensor?pipeline=other", "{\"params\":{}}",
                         json_body)
                .status,
            404u);
  // Every stage's params go through its own schema.
  refused(put_stage(d.port(), "recognizer", {{"stage", "recognizer.dtw"}, {"params", {{"k", "x"}}}}), 422,
          "invalid params");
}

TEST(PipelineEdit, HostileCallersCannotEditThePipeline) {
  daemon_process d(demo_chain());
  const std::string body = R"({"stage": "sensor.tcp", "params": {"listen": "127.0.0.1:0"}})";
  EXPECT_EQ(http_request(d.port(), "PUT", "/api/pipeline/stages/sensor", body,
                         {{"Content-Type", "application/json"}, {"Origin", "http://evil.example"}})
                .status,
            403u);
  EXPECT_EQ(http_request(d.port(), "PUT", "/api/pipeline/stages/sensor", body,
                         {{"Content-Type", "application/json"}, {"Host", "rebound.example:8080"}})
                .status,
            403u);
  EXPECT_EQ(
      http_request(d.port(), "PUT", "/api/pipeline/stages/sensor", body, {{"Content-Type", "text/plain"}})
          .status,
      415u);
  EXPECT_EQ(http_request(d.port(), "PUT", "/api/pipeline/stages/sensor",
                         "{\"params\":" + std::string(100, '[') + std::string(100, ']') + "}", json_body)
                .status,
            400u);
  EXPECT_EQ(http_request(d.port(), "PUT", "/api/pipeline/stages/sensor", R"({"params": {"rate": 1e999}})",
                         json_body)
                .status,
            400u);
  EXPECT_EQ(http_request(d.port(), "DELETE", "/api/pipeline/overlay", "", {{"Origin", "http://evil.example"}})
                .status,
            403u);
  EXPECT_EQ(pipeline_stage(d.port(), "sensor")["stage"], "sensor.replay");
}

TEST(PipelineEdit, TheOverlaySurvivesARestartAndABadOneStopsStartUpNamingIt) {
  const fs::path data = fs::temp_directory_path() / ("marionette-overlay-" + std::to_string(::getpid()));
  fs::remove_all(data);
  const json edit = {{"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:0"}, {"format", "json"}}}};
  {
    daemon_process d(demo_chain(), {}, data_options(data));
    ASSERT_EQ(put_stage(d.port(), "sensor", edit).status, 200u);
    EXPECT_EQ(d.stop(SIGTERM, 10000ms), 0);
  }
  {
    daemon_process d(demo_chain(), {}, data_options(data));
    const json s = pipeline_stage(d.port(), "sensor");
    EXPECT_EQ(s["stage"], "sensor.tcp");
    EXPECT_EQ(s["params"]["format"], "json");
    EXPECT_EQ(s["sources"]["source"], "overlay");
    EXPECT_EQ(s["sources"]["params"]["format"], "overlay");
    EXPECT_EQ(http_get(d.port(), "/api/pipeline/overlay").json()["pipelines"]["default"]["sensor"]["stage"],
              "sensor.tcp");
    // Undone over REST: the file's replay after the next restart too.
    ASSERT_EQ(http_request(d.port(), "DELETE", "/api/pipeline/overlay").status, 200u);
    EXPECT_EQ(d.stop(SIGTERM, 10000ms), 0);
  }
  {
    daemon_process d(demo_chain(), {}, data_options(data));
    EXPECT_EQ(pipeline_stage(d.port(), "sensor")["stage"], "sensor.replay");
    EXPECT_EQ(d.stop(SIGTERM, 10000ms), 0);
  }
  // An overlay whose params no longer pass the schema stops start-up, naming both files.
  std::ofstream(data / "overlay.json")
      << R"({"format": "marionette.overlay/1", "pipelines": {"default": {"sensor":
            {"stage": "sensor.tcp", "params": {"listen": "127.0.0.1:0", "format": "cvs"}}}}})";
  daemon_process probe(test_config(json::array()));
  const fs::path config = probe.dir() / "edited.json";
  json cfg = demo_chain();
  cfg["server"]["data_dir"] = data.string();
  std::ofstream(config) << cfg.dump();
  run_result run = run_marionette({"serve", "--config", config.string(), "--port", "0"});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find("pipeline[0].params.format"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("runtime edit kept in " + (data / "overlay.json").string()), std::string::npos)
      << run.err;
  std::ofstream(data / "overlay.json")
      << R"({"format": "marionette.overlay/1", "pipelines": {"default": []}})";
  const std::string overlay_path = (data / "overlay.json").string();
  run = run_marionette({"serve", "--config", config.string(), "--port", "0"});
  EXPECT_EQ(run.status, 2);
  EXPECT_NE(run.err.find(overlay_path + ": pipelines.default: must be an object of stage ids"),
            std::string::npos)
      << run.err;
  fs::remove_all(data);
}

TEST(PipelineEdit, ASensorThatCannotStartPutsTheOldOneBack) {
  daemon_process d(demo_chain());
  asio::io_context io;
  tcp::acceptor taken(io, {asio::ip::make_address("127.0.0.1"), 0});
  const uint16_t port = taken.local_endpoint().port();
  ASSERT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "emitted") > 0; }));
  const http_result r =
      put_stage(d.port(), "sensor",
                {{"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:" + std::to_string(port)}}}});
  EXPECT_EQ(r.status, 409u) << r.body;
  EXPECT_EQ(r.json()["error"], "stage not replaced");
  EXPECT_NE(r.json()["detail"].get<std::string>().find("start failed"), std::string::npos) << r.body;
  const json s = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(s["stage"], "sensor.replay");
  EXPECT_EQ(s["status"], "ok");
  const double had = stage_value(s, "emitted");
  EXPECT_TRUE(
      eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "emitted") > had + 10; }));
  EXPECT_FALSE(fs::exists(d.dir() / "data" / "overlay.json"));
}
