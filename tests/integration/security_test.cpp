// The daemon against the attacks a web page, a rebound host name, a stranger on the LAN or a
// careless client can make (docs/api.md, "Security"): each test is one attack on the real daemon
// over real sockets, asserting the refusal and that nothing else changed.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <unistd.h>

#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

namespace security_test {

const std::string source_dir = MARIONETTE_SOURCE_DIR;

// The demo's chain as the default config has it, but with a sensor port instead of the replay.
json demo_chain(const json& recognizer_params = json::object()) {
  return plugin_config(
      json::array({{{"id", "sensor"},
                    {"stage", "sensor.tcp"},
                    {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}},
                   {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
                   {{"id", "recognizer"}, {"stage", "recognizer.dtw"}, {"params", recognizer_params}},
                   {{"id", "synthesizer"},
                    {"stage", "synthesizer.ica"},
                    {"params", {{"clips_dir", source_dir + "/data/clips"}}}}}));
}

// The test stages with the slow route (test.poser's POST /api/test/slow).
json slow_chain() {
  return test_config(json::array({{{"id", "src"}, {"stage", "test.source"}, {"params", {{"count", 0}}}},
                                  {{"id", "poser"}, {"stage", "test.poser"}, {"params", json::object()}}}));
}

daemon_options with_data_dir(const fs::path& dir) {
  daemon_options o;
  o.data_dir = dir;
  return o;
}

daemon_options with_max_open_files(unsigned long n) {
  daemon_options o;
  o.max_open_files = n;
  return o;
}

fs::path store_file(const fs::path& data_dir) {
  return data_dir / "default" / "recognizer" / "templates.json";
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> class_names(uint16_t port) {
  const json list =
      http_get(port, "/api/templates").json();  // held: a loop over a temporary's member dangles
  std::vector<std::string> names;
  for (const auto& c : list["templates"]) names.push_back(c["name"]);
  return names;
}

const std::vector<std::string> demo_names{"digit0", "digit1", "digit4"};

// The value of a /metrics sample without labels.
std::optional<double> plain_metric(const std::string& text, const std::string& name) {
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line))
    if (line.rfind(name + " ", 0) == 0) return std::stod(line.substr(name.size() + 1));
  return std::nullopt;
}

// A daemon on the demo chain with the demo's templates imported.
struct demo_daemon {
  daemon_process d;
  explicit demo_daemon(json config = demo_chain()) : d(std::move(config)) {
    EXPECT_EQ(import_template_classes(d.port(), demo_templates()["classes"]), 201u);
  }
  demo_daemon(json config, daemon_options options) : d(std::move(config), {}, std::move(options)) {
    EXPECT_EQ(import_template_classes(d.port(), demo_templates()["classes"]), 201u);
  }
  uint16_t port() const { return d.port(); }
  fs::path data_dir() const { return d.dir() / "data"; }  // without options.data_dir
};

// ---------------------------------------------------------------------------------------------
// 1. A foreign page opening /ws, and the token on /ws.

TEST(Security, AForeignOriginIsRefusedOnTheStreamAndOnWritesWhileLoopbackPagesAndGamesGetIn) {
  json cfg = demo_chain();
  cfg["server"]["allowed_origins"] = {"https://studio.example"};
  demo_daemon d(cfg);
  const std::string port = std::to_string(d.port());

  const auto evil = ws_upgrade(d.port(), "/ws?topics=pose,gesture", {{"Origin", "http://evil.example"}});
  EXPECT_EQ(evil.status, 403u);
  EXPECT_EQ(json::parse(evil.body)["error"], "origin not allowed");
  EXPECT_NE(evil.body.find("server.allowed_origins"), std::string::npos) << evil.body;
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Origin", "null"}}).status, 403u);  // a sandboxed frame
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Origin", "http://127.0.0.1.evil.example:" + port}}).status, 403u);

  // Games and scripts send no Origin; the viewer's own page, other local pages and the listed
  // origin are let in.
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {}).status, 101u);
  for (const std::string& origin :
       std::vector<std::string>{"http://127.0.0.1:" + port, "http://localhost:5173", "http://[::1]:3000",
                                "https://studio.example"})
    EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Origin", origin}}).status, 101u) << origin;
  ws_client game(d.port(), "/ws?topics=pose");
  EXPECT_TRUE(game.read_json(5s));  // the skeleton

  // A write from the foreign page changes nothing; from a loopback page it works.
  const std::string before = file_text(store_file(d.data_dir()));
  const auto wipe = http_request(d.port(), "POST", "/api/templates", R"({"classes":[],"replace":true})",
                                 {{"Origin", "http://evil.example"}});
  EXPECT_EQ(wipe.status, 403u) << wipe.body;
  const auto stop =
      http_request(d.port(), "POST", "/api/recordings/stop", "", {{"Origin", "http://evil.example"}});
  EXPECT_EQ(stop.status, 403u) << "an empty body still needs an allowed Origin";
  EXPECT_EQ(class_names(d.port()), demo_names);
  EXPECT_EQ(file_text(store_file(d.data_dir())), before);
  EXPECT_EQ(
      http_request(d.port(), "DELETE", "/api/templates/digit4", "", {{"Origin", "http://localhost:8080"}})
          .status,
      200u);
  const std::string metrics = http_get(d.port(), "/metrics").body;
  EXPECT_EQ(metric_value(metrics, "marionette_http_request_faults_total", {"reason=\"foreign_origin\""}),
            5.0);
}

TEST(Security, WithATokenTheStreamNeedsItTooAsAHeaderOrInTheQuery) {
  json cfg = demo_chain();
  cfg["server"]["api_token"] = "s3cret-token-for-tests";
  daemon_process d(cfg);
  const auto none = ws_upgrade(d.port(), "/ws", {});
  EXPECT_EQ(none.status, 401u);
  EXPECT_NE(none.body.find("?token="), std::string::npos) << none.body;
  EXPECT_EQ(ws_upgrade(d.port(), "/ws?token=s3cret-token-for-test", {}).status, 401u);    // one short
  EXPECT_EQ(ws_upgrade(d.port(), "/ws?token=s3cret-token-for-testsX", {}).status, 401u);  // one long
  EXPECT_EQ(ws_upgrade(d.port(), "/ws?topics=pose&token=s3cret-token-for-tests", {}).status, 101u);
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Authorization", "Bearer s3cret-token-for-tests"}}).status, 101u);
  // The scheme is case-insensitive (RFC 7235); the token is not.
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Authorization", "bearer s3cret-token-for-tests"}}).status, 101u);
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Authorization", "Bearer S3CRET-TOKEN-FOR-TESTS"}}).status, 401u);
  // The right token from a foreign page is still refused: the Origin check comes first.
  EXPECT_EQ(
      ws_upgrade(d.port(), "/ws?token=s3cret-token-for-tests", {{"Origin", "http://evil.example"}}).status,
      403u);
  const auto write = http_request(d.port(), "POST", "/api/templates", demo_templates().dump(),
                                  {{"Authorization", "BEARER s3cret-token-for-tests"}});
  EXPECT_EQ(write.status, 201u) << write.body;
  EXPECT_EQ(http_get(d.port(), "/api/health").json()["auth"]["token_required"], true);
}

// ---------------------------------------------------------------------------------------------
// 2. DNS rebinding: a page of evil.example whose name now resolves to 127.0.0.1.

TEST(Security, ARequestForAnotherHostNameIsRefusedBeforeRouting) {
  json cfg = demo_chain();
  cfg["server"]["allowed_hosts"] = {"marionette.lan"};
  demo_daemon d(cfg);
  const std::string port = std::to_string(d.port());
  for (const std::string target :
       std::vector<const char*>{"/api/templates?export=1", "/", "/api/health", "/metrics"}) {
    const auto r = http_request(d.port(), "GET", target, "", {{"Host", "evil.example:" + port}});
    EXPECT_EQ(r.status, 403u) << target;
    EXPECT_EQ(r.json()["error"], "host not allowed") << target;
    EXPECT_EQ(r.body.find("digit0"), std::string::npos) << target;
  }
  EXPECT_EQ(ws_upgrade(d.port(), "/ws", {{"Host", "evil.example:" + port}}).status, 403u);
  // Rebinding a name can only change where it points, so an address is safe, as are the
  // loopback names and the names the config lists.
  for (const std::string& host : std::vector<std::string>{
           "127.0.0.1:" + port, "localhost:" + port, "LocalHost.:" + port, "[::1]:" + port,
           "192.168.1.20:" + port, "app.localhost:" + port, "marionette.lan:" + port})
    EXPECT_EQ(http_request(d.port(), "GET", "/api/templates?export=1", "", {{"Host", host}}).status, 200u)
        << host;
  EXPECT_EQ(http_request(d.port(), "GET", "/", "", {{"Host", "marionette.lan.evil.example"}}).status, 403u);
}

// ---------------------------------------------------------------------------------------------
// 3. Writes a page can send without a preflight (text/plain, forms), and preflights.

TEST(Security, JsonRoutesTakeOnlyJsonAndCrossOriginPreflightsAreNotAnswered) {
  demo_daemon d;
  const std::string before = file_text(store_file(d.data_dir()));
  const auto plain = http_request(d.port(), "POST", "/api/templates", R"({"classes":[],"replace":true})",
                                  {{"Content-Type", "text/plain"}});
  EXPECT_EQ(plain.status, 415u) << plain.body;
  EXPECT_EQ(plain.json()["detail"], "send Content-Type: application/json");
  const auto form = http_request(d.port(), "POST", "/api/recordings", "template=digit0&mode=manual",
                                 {{"Content-Type", "application/x-www-form-urlencoded"}});
  EXPECT_EQ(form.status, 415u) << form.body;
  const auto multipart = http_request(d.port(), "PUT", "/api/templates/digit0", R"({"threshold":0})",
                                      {{"Content-Type", "multipart/form-data; boundary=x"}});
  EXPECT_EQ(multipart.status, 415u);
  EXPECT_EQ(http_request(d.port(), "POST", "/api/recordings/stop").json()["error"],
            "no recording in progress");
  EXPECT_EQ(class_names(d.port()), demo_names);
  EXPECT_EQ(file_text(store_file(d.data_dir())), before);
  // Parameters and case of the media type do not matter.
  EXPECT_EQ(http_request(d.port(), "PUT", "/api/templates/digit0", R"({"threshold":null})",
                         {{"Content-Type", "Application/JSON; charset=utf-8"}})
                .status,
            200u);
  const auto preflight =
      http_request(d.port(), "OPTIONS", "/api/templates", "",
                   {{"Origin", "http://evil.example"}, {"Access-Control-Request-Method", "POST"}});
  EXPECT_EQ(preflight.status, 405u);
  EXPECT_EQ(preflight.headers.count("access-control-allow-origin"), 0u);
}

// ---------------------------------------------------------------------------------------------
// 4. JSON nested deeply enough to overflow a recursive walk.

TEST(Security, DeeplyNestedJsonIsRefusedWhereverItComesFrom) {
  demo_daemon d;
  const std::string deep = std::string(150000, '[') + std::string(150000, ']');
  const auto r = http_request(d.port(), "POST", "/api/templates", R"({"classes":[],"dims":)" + deep + "}");
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.json()["error"], "JSON nested too deeply");
  EXPECT_EQ(r.json()["detail"], "the limit is 64 levels of arrays and objects");
  // Under the limit, an error names the value without writing it out again.
  const std::string shallow = std::string(60, '[') + std::string(60, ']');
  const auto under =
      http_request(d.port(), "POST", "/api/templates", R"({"classes":[],"dims":)" + shallow + "}");
  EXPECT_EQ(under.status, 422u);
  EXPECT_NE(under.json()["detail"].get<std::string>().find("the set has an array of 1 feature dimensions"),
            std::string::npos)
      << under.body;
  for (const std::string route :
       std::vector<const char*>{"/api/mappings", "/api/recordings", "/api/templates/digit0/examples"})
    EXPECT_EQ(http_request(d.port(), "POST", route, R"({"x":)" + deep + "}").status, 400u) << route;
  EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
  EXPECT_EQ(class_names(d.port()), demo_names);

  // A config nested as deeply stops start-up with the file and the limit, not a crash.
  const fs::path config = d.d.dir() / "deep.json";
  std::ofstream(config) << R"({"server": {"port": 0}, "pipeline": )" << deep << "}";
  const auto run = run_marionette({"serve", "--config", config.string()});
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_NE(run.err.find(config.string() + ": JSON nested deeper than 64 levels"), std::string::npos)
      << run.err;
}

// ---------------------------------------------------------------------------------------------
// 5. Numbers that poison the store, and a store with one bad entry.

TEST(Security, HugeNumbersAreRefusedBeforeAnythingChanges) {
  demo_daemon d;
  const std::string before = file_text(store_file(d.data_dir()));
  json samples = json::array();
  for (int i = 0; i < 10; ++i)
    samples.push_back({{"t", i * 0.01},
                       {"linear_accel", {1e308, 0, 0}},
                       {"gyro", {0, 0, 0}},
                       {"euler", {0, 0, 0}},
                       {"accel", {0, 0, 9.8}},
                       {"mag", {20, 0, -40}}});
  const auto poison = http_request(d.port(), "POST", "/api/templates",
                                   json{{"name", "poison"}, {"examples", {{{"samples", samples}}}}}.dump());
  EXPECT_EQ(poison.status, 422u) << poison.body;
  EXPECT_NE(poison.body.find("from -1e4 to 1e4"), std::string::npos) << poison.body;
  json features = demo_templates()["classes"][0];
  features["name"] = "poison2";
  features["examples"][0]["features"][3][2] = 1e300;
  EXPECT_EQ(import_template_classes(d.port(), json::array({features})), 422u);
  features["examples"][0]["features"][3][2] = 0.5;
  features["threshold"] = 1e300;
  EXPECT_EQ(import_template_classes(d.port(), json::array({features})), 422u);
  // 1e400 does not fit a double: not a number the daemon reads.
  const auto overflow = http_request(d.port(), "PUT", "/api/templates/digit0", R"({"threshold": 1e400})");
  EXPECT_EQ(overflow.status, 400u) << overflow.body;
  EXPECT_EQ(overflow.json()["error"], "invalid JSON");
  EXPECT_EQ(http_request(d.port(), "POST", "/api/mappings",
                         R"({"gesture":"digit0","clip":"walk","joints":["rightArm"],"alpha":1e400})")
                .status,
            400u);
  EXPECT_EQ(class_names(d.port()), demo_names);
  EXPECT_EQ(file_text(store_file(d.data_dir())), before);
}

TEST(Security, AStoreWithOneBadClassStartsWithTheOthersAndKeepsTheFileAsItWas) {
  const fs::path data = fs::temp_directory_path() / ("marionette-bad-store-" + std::to_string(::getpid()));
  fs::remove_all(data);
  json store = demo_templates();
  store["classes"][2]["examples"][1]["features"][5][0] = nullptr;  // what a NaN was saved as
  fs::create_directories(store_file(data).parent_path());
  const std::string bad = store.dump();
  std::ofstream(store_file(data)) << bad;
  {
    daemon_process d(demo_chain(), {}, with_data_dir(data));
    EXPECT_EQ(class_names(d.port()), (std::vector<std::string>{"digit0", "digit1"}));
    const json unreadable = http_get(d.port(), "/api/templates").json()["unreadable"];
    ASSERT_EQ(unreadable.size(), 1u);
    EXPECT_EQ(unreadable[0], "classes[2] (\"digit4\"): examples[1].features[5]: must hold numbers only");
    EXPECT_TRUE(wait_for_log(d, "left out: classes\\[2\\]", 1s));
  }
  std::vector<fs::path> kept;
  for (const auto& e : fs::directory_iterator(store_file(data).parent_path()))
    if (e.path().filename().string().rfind("templates.json.unreadable-", 0) == 0) kept.push_back(e.path());
  ASSERT_EQ(kept.size(), 1u);
  EXPECT_EQ(file_text(kept[0]), bad);  // nothing the user had is lost
  // The store was rewritten with what read, so the next start is clean.
  daemon_process again(demo_chain(), {}, with_data_dir(data));
  EXPECT_EQ(class_names(again.port()), (std::vector<std::string>{"digit0", "digit1"}));
  EXPECT_TRUE(http_get(again.port(), "/api/templates").json()["unreadable"].empty());
  fs::remove_all(data);
}

// ---------------------------------------------------------------------------------------------
// 6. A class big enough to hold the pipeline thread for a minute.

// "c12": appended piece by piece (gcc 12 warns falsely about "c" + std::to_string(i)).
std::string numbered(const char* prefix, int i) {
  std::string s = prefix;
  s += std::to_string(i);
  return s;
}

json tiny_examples(size_t n, size_t dims, size_t rows = 3) {
  json examples = json::array();
  for (size_t i = 0; i < n; ++i) {
    json features = json::array();
    for (size_t r = 0; r < rows; ++r)
      features.push_back(std::vector<double>(dims, 0.001 * static_cast<double>(i + r)));
    examples.push_back({{"features", features}});
  }
  return examples;
}

TEST(Security, RequestsOverTheStoreLimitsAreRefusedNamingTheLimit) {
  demo_daemon d;
  const size_t dims = http_get(d.port(), "/api/templates").json()["dims"];
  const json limits = http_get(d.port(), "/api/templates").json()["limits"];
  EXPECT_EQ(limits, (json{{"classes", 64},
                          {"examples_per_class", 32},
                          {"samples_per_example", 2000},
                          {"examples_per_request", 256}}));
  const std::string before = file_text(store_file(d.data_dir()));

  // The issue's flood: 16,000 two-row examples of zeros in under a megabyte.
  json zeros = json::array();
  for (int i = 0; i < 16000; ++i)
    zeros.push_back({{"features", {std::vector<int>(dims, 0), std::vector<int>(dims, 0)}}});
  const json flood{{"classes", {{{"name", "flood"}, {"examples", zeros}}}}};
  ASSERT_LT(flood.dump().size(), 1024u * 1024u);
  const auto r = http_request(d.port(), "POST", "/api/templates", flood.dump());
  EXPECT_EQ(r.status, 422u);
  EXPECT_EQ(r.json()["error"], "too many examples");
  EXPECT_EQ(r.json()["detail"],
            "classes[0]: 16000 examples, over the limit of 32 (limits.examples_per_class)");

  const auto one = http_request(d.port(), "POST", "/api/templates",
                                json{{"name", "flood"}, {"examples", tiny_examples(33, dims)}}.dump());
  EXPECT_EQ(one.json()["detail"], "flood: 33 examples, over the limit of 32 (limits.examples_per_class)");

  json many = json::array();
  for (int i = 0; i < 62; ++i)
    many.push_back({{"name", numbered("c", i)}, {"examples", tiny_examples(2, dims)}});
  const auto classes = http_request(d.port(), "POST", "/api/templates", json{{"classes", many}}.dump());
  EXPECT_EQ(classes.json()["error"], "too many classes") << classes.body;

  json wide = json::array();
  for (int i = 0; i < 9; ++i)
    wide.push_back({{"name", numbered("w", i)}, {"examples", tiny_examples(30, dims)}});
  EXPECT_EQ(http_request(d.port(), "POST", "/api/templates", json{{"classes", wide}}.dump()).json()["error"],
            "import too large");

  json long_example = tiny_examples(1, dims, 2001);
  const auto length =
      http_request(d.port(), "POST", "/api/templates/digit0/examples", long_example[0].dump());
  EXPECT_EQ(length.json()["detail"],
            "example.features: 2001 samples, over the limit of 2000 (limits.samples_per_example)");

  EXPECT_EQ(class_names(d.port()), demo_names);
  EXPECT_EQ(file_text(store_file(d.data_dir())), before);
  // Within the limits, the same shapes are taken.
  EXPECT_EQ(http_request(d.port(), "POST", "/api/templates",
                         json{{"name", "small"}, {"examples", tiny_examples(32, dims)}}.dump())
                .status,
            201u);
}

TEST(Security, AManualRecordingNobodyStopsIsDroppedAtTheLimit) {
  daemon_process d(demo_chain({{"limits", {{"samples_per_example", 50}}}}));
  const uint16_t sensor_port = logged_sensor_port(d);
  ASSERT_EQ(
      http_request(d.port(), "POST", "/api/recordings", R"({"template":"long","mode":"manual"})").status,
      202u);
  const csv_recording rec = read_csv_recording(demo_replay_path());
  csv_sensor_feed feed(sensor_port, rec.header);
  feed.send(rec, 0.0, 2.0);  // about 100 samples
  ASSERT_TRUE(
      eventually([&] { return stage_value(pipeline_stage(d.port(), "recognizer"), "received") >= 60; }));
  ASSERT_TRUE(eventually(
      [&] { return stage_value(pipeline_stage(d.port(), "recognizer"), "recordings_abandoned") == 1; }));
  const auto stop = http_request(d.port(), "POST", "/api/recordings/stop");
  EXPECT_EQ(stop.status, 409u);
  EXPECT_EQ(stop.json()["error"], "recording abandoned");
  EXPECT_TRUE(class_names(d.port()).empty());
}

// ---------------------------------------------------------------------------------------------
// 7. Out of file descriptors.

double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  std::istringstream fields(text.substr(text.rfind(')') + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14) utime = std::stod(f);
    if (i == 15) stime = std::stod(f);
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

size_t count_lines(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

std::vector<boost::asio::ip::tcp::socket> open_idle(boost::asio::io_context& io, uint16_t port, size_t n) {
  std::vector<boost::asio::ip::tcp::socket> sockets;
  for (size_t i = 0; i < n; ++i) {
    sockets.emplace_back(io);
    sockets.back().connect({boost::asio::ip::make_address("127.0.0.1"), port});
  }
  return sockets;
}

TEST(Security, TheConnectionCapFitsTheDescriptorLimitAndIdleConnectionsAreClosed) {
  json cfg = slow_chain();
  cfg["server"]["read_timeout"] = 1.0;
  daemon_process d(cfg, {}, with_max_open_files(256));
  EXPECT_TRUE(
      wait_for_log(d, "server.max_connections 4096 lowered to 192: the process may open 256 files", 1s));
  EXPECT_EQ(plain_metric(http_get(d.port(), "/metrics").body, "marionette_http_connection_cap"), 192.0);
  {
    boost::asio::io_context io;
    auto idle = open_idle(io, d.port(), 400);  // never send a byte
    // The ones over the cap were answered 503 at once; the others are closed after read_timeout.
    ASSERT_TRUE(eventually(
        [&] {
          try {
            return http_get(d.port(), "/api/health").status == 200;
          } catch (...) {
            return false;
          }
        },
        10s));
  }
  const std::string text = d.stderr_text();
  EXPECT_EQ(count_lines(text, "accept failed"), 0u) << "the cap keeps accept() within the limit";
  const std::string after = http_get(d.port(), "/metrics").body;
  EXPECT_GE(plain_metric(after, "marionette_http_refused_total").value_or(0), 200.0) << after;
}

TEST(Security, AcceptErrorsPauseTheAcceptLoopInsteadOfSpinning) {
  // No pipeline: the daemon's own server is what runs out of descriptors.
  json cfg = {{"server", {{"bind", "127.0.0.1"}, {"port", 0}, {"read_timeout", 30.0}}},
              {"plugin_dirs", json::array()}};
  daemon_options options;
#ifdef MARIONETTE_SANITIZED
  // UBSan checks the target of a virtual call through a pipe, which a process out of descriptors
  // cannot open, and then reports the call as undefined: this daemon is the same code built
  // without sanitizers (scripts/test builds it before this tree).
  options.binary = unsanitized_binary();
  ASSERT_TRUE(options.binary) << "no daemon built without sanitizers: build build/ first, or set "
                                 "MARIONETTE_UNSANITIZED_BIN";
#endif
  daemon_process d(cfg, {}, options);
  boost::asio::io_context io;
  auto held = open_idle(io, d.port(), 20);
  ASSERT_TRUE(eventually([&] {
    return plain_metric(http_get(d.port(), "/metrics").body, "marionette_http_connections").value_or(0) >= 21;
  }));
  // Now the daemon may open no more files than it has open: every accept fails (EMFILE).
  size_t open_now = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator("/proc/" + std::to_string(d.pid()) + "/fd"))
    ++open_now;
  const rlimit tight{open_now, 20000};
  ASSERT_EQ(::prlimit(d.pid(), RLIMIT_NOFILE, &tight, nullptr), 0);
  const double cpu_before = cpu_seconds(d.pid());
  auto waiting = open_idle(io, d.port(), 50);  // queued in the backlog, accepts failing
  std::this_thread::sleep_for(3s);
  const double cpu = cpu_seconds(d.pid()) - cpu_before;
  EXPECT_LT(cpu, 0.5) << "a spinning accept loop burns a core";
  const std::string text = d.stderr_text();
  EXPECT_GE(count_lines(text, "accept failed: Too many open files"), 1u) << text;
  EXPECT_LE(count_lines(text, "accept failed"), 12u) << "at a bounded rate";
  // Descriptors back: the queued connections are taken up and served.
  held.clear();
  waiting.clear();
  const rlimit roomy{20000, 20000};
  ASSERT_EQ(::prlimit(d.pid(), RLIMIT_NOFILE, &roomy, nullptr), 0);
  EXPECT_TRUE(eventually([&] { return http_get(d.port(), "/api/health").status == 200; }, 10s));
  EXPECT_GE(
      plain_metric(http_get(d.port(), "/metrics").body, "marionette_http_accept_errors_total").value_or(0),
      1.0);
}

TEST(Security, AnIdleKeepAliveConnectionIsClosedAfterKeepAliveTimeout) {
  json cfg = slow_chain();
  cfg["server"]["keep_alive_timeout"] = 0.3;
  daemon_process d(cfg);
  boost::asio::io_context io;
  boost::asio::ip::tcp::socket socket(io);
  socket.connect({boost::asio::ip::make_address("127.0.0.1"), d.port()});
  boost::asio::write(socket,
                     boost::asio::buffer(std::string("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")));
  boost::beast::flat_buffer buffer;
  boost::beast::http::response<boost::beast::http::string_body> res;
  boost::beast::http::read(socket, buffer, res);
  EXPECT_EQ(res.result_int(), 200u);
  EXPECT_TRUE(res.keep_alive());
  // Then silence: the server closes the connection after keep_alive_timeout (read_timeout is 15 s).
  const timeval patience{3, 0};
  ::setsockopt(socket.native_handle(), SOL_SOCKET, SO_RCVTIMEO, &patience, sizeof patience);
  const auto t0 = std::chrono::steady_clock::now();
  char byte;
  const ssize_t n = ::recv(socket.native_handle(), &byte, 1, 0);
  EXPECT_EQ(n, 0) << "an orderly close, not a timeout of the test's own read";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2500ms);
  EXPECT_GE(plain_metric(http_get(d.port(), "/metrics").body, "marionette_http_timeouts_total").value_or(0),
            1.0);
}

// ---------------------------------------------------------------------------------------------
// 8. A write that fails (a full disk) leaves memory as the disk.

// A small file system of its own for the data dir: tmpfs when the test may mount one, else the
// daemon's file size limit (RLIMIT_FSIZE), which fails its writes the same way (EFBIG).
struct tiny_disk {
  fs::path dir;
  bool mounted = false;
  tiny_disk() : dir(fs::temp_directory_path() / ("marionette-tmpfs-" + std::to_string(::getpid()))) {
    fs::create_directories(dir);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, "size=2m") == 0;
    std::cout << (mounted ? "data dir on a 2 MB tmpfs\n" : "no tmpfs (not root): using RLIMIT_FSIZE\n");
  }
  ~tiny_disk() {
    if (mounted) ::umount(dir.c_str());
    fs::remove_all(dir);
  }
  // Takes every byte still free (tmpfs) or lets the daemon write no file over 64 kB.
  void fill(pid_t daemon) {
    if (mounted) {
      std::ofstream filler(dir / "filler", std::ios::binary);
      const std::string block(4096, 'x');
      while (filler.write(block.data(), block.size())) {
      }
    } else {
      const rlimit small{64 * 1024, RLIM_INFINITY};
      ASSERT_EQ(::prlimit(daemon, RLIMIT_FSIZE, &small, nullptr), 0);
    }
  }
  void free(pid_t daemon) {
    if (mounted) {
      fs::remove(dir / "filler");
    } else {
      const rlimit any{RLIM_INFINITY, RLIM_INFINITY};
      ASSERT_EQ(::prlimit(daemon, RLIMIT_FSIZE, &any, nullptr), 0);
    }
  }
};

TEST(Security, AWriteThatFailsChangesNothingAndSaysNoPath) {
  tiny_disk disk;
  demo_daemon d(demo_chain(), with_data_dir(disk.dir));
  const fs::path store = store_file(disk.dir);
  const std::string before = file_text(store);
  const auto mapping =
      json{{"id", "m1"}, {"gesture", "digit0"}, {"clip", "walk"}, {"joints", {"rightArm"}}, {"alpha", 0.5}};
  disk.fill(d.d.pid());

  json extra = demo_templates()["classes"][0];
  extra["name"] = "digit9";
  const auto add = http_request(d.port(), "POST", "/api/templates", json{{"classes", {extra}}}.dump());
  EXPECT_EQ(add.status, 500u) << add.body;
  EXPECT_EQ(add.json()["error"], "cannot save");
  EXPECT_EQ(add.body.find(disk.dir.string()), std::string::npos) << add.body;
  EXPECT_EQ(add.body.find("/tmp"), std::string::npos) << add.body;
  const auto del = http_request(d.port(), "DELETE", "/api/templates/digit0");
  EXPECT_EQ(del.status, 500u) << del.body;
  const auto put = http_request(d.port(), "PUT", "/api/templates/digit1", R"({"threshold": 0.01})");
  EXPECT_EQ(put.status, 500u) << put.body;
  EXPECT_EQ(http_request(d.port(), "POST", "/api/mappings", mapping.dump()).status, 500u);

  EXPECT_EQ(class_names(d.port()), demo_names);
  EXPECT_EQ(http_get(d.port(), "/api/templates/digit9").status, 404u);
  EXPECT_NE(http_get(d.port(), "/api/templates/digit1").json()["threshold"], 0.01);
  EXPECT_EQ(http_get(d.port(), "/api/mappings/m1").status, 404u);
  EXPECT_EQ(file_text(store), before);
  EXPECT_TRUE(wait_for_log(d.d, "cannot|No space left|File too large", 1s));

  // Room again: the same requests work, and what they did is on disk.
  disk.free(d.d.pid());
  EXPECT_EQ(http_request(d.port(), "POST", "/api/templates", json{{"classes", {extra}}}.dump()).status, 201u);
  EXPECT_EQ(http_request(d.port(), "DELETE", "/api/templates/digit0").status, 200u);
  const json saved = json::parse(file_text(store));
  std::vector<std::string> names;
  for (const auto& c : saved["classes"]) names.push_back(c["name"]);
  EXPECT_EQ(names, (std::vector<std::string>{"digit1", "digit4", "digit9"}));
}

// ---------------------------------------------------------------------------------------------
// 9. A web page posting to the sensor port.

TEST(Security, AnHttpRequestOnTheSensorPortNeitherDisplacesTheSensorNorBecomesSamples) {
  json cfg = demo_chain();
  cfg["pipeline"][0]["params"]["replace_silent_s"] = 30;  // the sensor counts as streaming throughout
  daemon_process d(cfg);
  const uint16_t sensor_port = logged_sensor_port(d);
  const csv_recording rec = read_csv_recording(demo_replay_path());
  const std::string page_post = "POST / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(sensor_port) +
                                "\r\nOrigin: http://evil.example\r\nContent-Type: text/plain\r\n\r\n" +
                                rec.lines[100] + "\n" + rec.lines[101] + "\n" + rec.lines[102] + "\n";
  double total = 0;
  {
    csv_sensor_feed sensor(sensor_port, rec.header);
    const double first = static_cast<double>(sensor.send(rec, 0.0, 0.5));
    ASSERT_GT(first, 10);
    ASSERT_TRUE(
        eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "emitted") == first; }));
    raw_exchange(sensor_port, page_post, 1000ms);
    ASSERT_TRUE(eventually(
        [&] { return stage_value(pipeline_stage(d.port(), "sensor"), "connections_refused") == 1; }));
    total = first + static_cast<double>(sensor.send(rec, 0.5, 1.0));  // the sensor's connection stays
    ASSERT_TRUE(
        eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "emitted") == total; }));
  }
  ASSERT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "connected") == 0; }));
  raw_exchange(sensor_port, page_post, 1000ms);  // with no sensor connected
  ASSERT_TRUE(eventually(
      [&] { return stage_value(pipeline_stage(d.port(), "sensor"), "dropped.http_request") == 1; }));
  const json sensor = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage_value(sensor, "emitted"), total);
  EXPECT_EQ(stage_value(sensor, "dropped.malformed"), 0) << "no header or body line was parsed";
}

// ---------------------------------------------------------------------------------------------
// 10. One datagram from the far future.

TEST(Security, OneFutureTimestampOverUdpCostsTwoSamplesAndTheClockResyncs) {
  daemon_process d(plugin_config(
      json::array({{{"id", "sensor"},
                    {"stage", "sensor.udp"},
                    {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}},
                   {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}}})));
  const uint16_t sensor_port = logged_sensor_port(d);
  boost::asio::io_context io;
  boost::asio::ip::udp::socket socket(io, boost::asio::ip::udp::v4());
  const boost::asio::ip::udp::endpoint to(boost::asio::ip::make_address("127.0.0.1"), sensor_port);
  const auto send = [&](double t) {
    socket.send_to(boost::asio::buffer(std::to_string(t) + ",0.01,0,0,0,0,9.8,20,0,-40,0\n"), to);
    std::this_thread::sleep_for(2ms);
  };
  for (int i = 0; i < 20; ++i) send(1.0 + i * 0.01);
  send(1e15);
  for (int i = 20; i < 60; ++i) send(1.0 + i * 0.01);
  ASSERT_TRUE(
      eventually([&] { return stage_value(pipeline_stage(d.port(), "sensor"), "time_resyncs") == 1; }));
  ASSERT_TRUE(eventually([&] { return stage_value(pipeline_stage(d.port(), "fusion"), "emitted") == 59; }))
      << http_get(d.port(), "/api/pipeline").body;
  const json sensor = pipeline_stage(d.port(), "sensor");
  EXPECT_EQ(stage_value(sensor, "emitted"), 59);  // 61 sent, 2 dropped before the resync
  EXPECT_EQ(stage_value(sensor, "dropped.time_backwards"), 2);
  EXPECT_EQ(stage_value(pipeline_stage(d.port(), "fusion"), "time_restarts"), 1)
      << "fusion follows the new clock";
}

// ---------------------------------------------------------------------------------------------
// The REST queue, and a daemon bound to the network.

TEST(Security, TheRestQueueIsBoundedAndSkipsRequestsWhoseClientHasGone) {
  json cfg = slow_chain();
  cfg["server"]["max_queued_requests"] = 2;
  daemon_process d(cfg);
  std::vector<std::thread> clients;
  std::mutex mutex;
  std::map<unsigned, unsigned> statuses;
  for (int i = 0; i < 8; ++i)
    clients.emplace_back([&] {
      const auto r = http_request(d.port(), "POST", "/api/test/slow", R"({"ms": 300})");
      std::lock_guard lock(mutex);
      ++statuses[r.status];
      if (r.status == 503) {
        EXPECT_EQ(r.headers.at("retry-after"), "1");
      }
    });
  for (auto& c : clients) c.join();
  EXPECT_GE(statuses[503], 4u);
  EXPECT_EQ(statuses[503] + statuses[200], 8u);
  const json queue = http_get(d.port(), "/api/pipeline").json()["rest_queue"];
  EXPECT_EQ(queue["refused"], statuses[503]);
  EXPECT_EQ(queue["limit"], 2);

  // A request whose client hangs up while it waits is not run.
  const uint64_t handled = http_get(d.port(), "/api/test/state").json()["slow_handled"];
  std::thread busy([&] { http_request(d.port(), "POST", "/api/test/slow", R"({"ms": 1500})"); });
  std::this_thread::sleep_for(100ms);
  {
    const std::string body = R"({"ms": 0})";
    boost::asio::io_context io;
    boost::asio::ip::tcp::socket impatient(io);
    impatient.connect({boost::asio::ip::make_address("127.0.0.1"), d.port()});
    boost::asio::write(impatient, boost::asio::buffer("POST /api/test/slow HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                                      "Content-Type: application/json\r\nContent-Length: " +
                                                      std::to_string(body.size()) + "\r\n\r\n" + body));
    ASSERT_TRUE(
        eventually([&] { return http_get(d.port(), "/api/pipeline").json()["rest_queue"]["pending"] == 1; }));
  }  // it hangs up before its turn
  busy.join();
  EXPECT_TRUE(
      eventually([&] { return http_get(d.port(), "/api/pipeline").json()["rest_queue"]["abandoned"] == 1; }));
  EXPECT_EQ(http_get(d.port(), "/api/test/state").json()["slow_handled"], handled + 1);
}

TEST(Security, ANetworkBindWithoutATokenRefusesToStart) {
  const fs::path dir = fs::temp_directory_path() / ("marionette-bind-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  json cfg = slow_chain();
  cfg["server"]["bind"] = "0.0.0.0";
  cfg["server"]["data_dir"] = (dir / "data").string();
  std::ofstream(dir / "open.json") << cfg.dump();
  const auto open = run_marionette({"serve", "--config", (dir / "open.json").string()});
  EXPECT_EQ(open.status, 2);
  EXPECT_NE(
      open.err.find("server.bind: 0.0.0.0 is reachable from the network, and server.api_token is not set"),
      std::string::npos)
      << open.err;
  // The command line's --bind is held to the same rule.
  cfg["server"]["bind"] = "127.0.0.1";
  std::ofstream(dir / "local.json") << cfg.dump();
  const auto flag = run_marionette({"serve", "--config", (dir / "local.json").string(), "--bind", "::"});
  EXPECT_EQ(flag.status, 2) << flag.err;
  EXPECT_NE(flag.err.find("server.api_token"), std::string::npos) << flag.err;
  fs::remove_all(dir);
}

}  // namespace security_test
