// The real daemon process over real sockets: REST, static files, limits, token, WebSocket stream,
// slow-client isolation, clean shutdown and start-up failures.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

// A source at `rate` Hz into the test poser (a gesture every 50 samples).
json streaming_pipeline(double rate = 200) {
  return json::array({{{"id", "sensor"}, {"stage", "test.source"}, {"params", {{"rate_hz", rate}}}},
                      {{"id", "synthesizer"}, {"stage", "test.poser"}, {"params", {{"gesture_every", 50}}}}});
}

uint64_t stage_counter(const json& pipeline, const std::string& stage, const std::string& counter) {
  for (const auto& s : pipeline["stages"])
    if (s["id"] == stage) return s["counters"][counter].get<uint64_t>();
  return 0;
}

}  // namespace

TEST(Daemon, HealthPluginsAndPipelineCountersAdvance) {
  daemon_process d(test_config(streaming_pipeline()));
  const auto health = http_get(d.port(), "/api/health");
  EXPECT_EQ(health.status, 200u);
  EXPECT_EQ(health.headers.at("content-type"), "application/json");
  EXPECT_EQ(health.json()["status"], "ok");

  // The daemon's own modules (found beside its executable, shipped) and the config's test stages.
  const json plugins = http_get(d.port(), "/api/plugins").json();
  std::map<std::string, bool> shipped;
  for (const auto& m : plugins["modules"]) {
    EXPECT_EQ(m["status"], "ok") << m["origin"];
    shipped[m["name"].get<std::string>()] = m["shipped"].get<bool>();
  }
  EXPECT_EQ(shipped.size(), 6u);
  EXPECT_FALSE(shipped.at("marionette-test-stages"));
  EXPECT_TRUE(shipped.at("marionette-fusion"));
  EXPECT_EQ(plugins["configured"][0]["status"], "ok");
  EXPECT_EQ(plugins["configured"][1]["stage"], "test.poser");

  const json first = http_get(d.port(), "/api/pipeline").json();
  std::this_thread::sleep_for(300ms);
  const json second = http_get(d.port(), "/api/pipeline").json();
  EXPECT_EQ(second["name"], "default");
  EXPECT_EQ(second["stages"][0]["params"]["rate_hz"], 200);  // effective params shown
  EXPECT_EQ(second["stages"][1]["params"]["gesture_every"], 50);
  EXPECT_GT(stage_counter(second, "sensor", "emitted"), stage_counter(first, "sensor", "emitted"));
  EXPECT_GT(stage_counter(second, "synthesizer", "received"),
            stage_counter(first, "synthesizer", "received"));
  EXPECT_EQ(stage_counter(second, "synthesizer", "errors"), 0u);
}

TEST(Daemon, MetricsAreValidPrometheusText) {
  daemon_process d(test_config(streaming_pipeline()));
  std::this_thread::sleep_for(200ms);
  const auto r = http_get(d.port(), "/metrics");
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.headers.at("content-type"), "text/plain; version=0.0.4; charset=utf-8");
  // Text exposition format: HELP and TYPE comments, then samples `name{label="v",...} value`.
  const std::regex help(R"(# HELP [a-zA-Z_:][a-zA-Z0-9_:]* .*)");
  const std::regex type(R"(# TYPE ([a-zA-Z_:][a-zA-Z0-9_:]*) (counter|gauge|histogram|summary|untyped))");
  const std::regex sample(
      R"(([a-zA-Z_:][a-zA-Z0-9_:]*)(\{([a-zA-Z_][a-zA-Z0-9_]*="([^"\\]|\\.)*")(,[a-zA-Z_][a-zA-Z0-9_]*="([^"\\]|\\.)*")*\})? (-?[0-9.eE+-]+|NaN|\+Inf|-Inf))");
  std::set<std::string> typed;
  std::map<std::string, double> values;
  std::istringstream lines(r.body);
  std::string line;
  size_t samples = 0;
  while (std::getline(lines, line)) {
    std::smatch m;
    if (std::regex_match(line, m, type)) {
      EXPECT_TRUE(typed.insert(m[1]).second) << "TYPE given twice: " << line;
    } else if (std::regex_match(line, help)) {
    } else if (std::regex_match(line, m, sample)) {
      // A histogram's samples are its family's name with _bucket, _sum or _count.
      const std::string name = m[1];
      const std::string family = std::regex_replace(name, std::regex("_(bucket|sum|count)$"), "");
      EXPECT_TRUE(typed.count(name) || typed.count(family)) << "sample before its TYPE: " << line;
      ++samples;
      values[line.substr(0, line.rfind(' '))] = std::stod(line.substr(line.rfind(' ') + 1));
    } else {
      ADD_FAILURE() << "not Prometheus text: " << line;
    }
  }
  EXPECT_GT(samples, 20u);
  EXPECT_GT((values["marionette_stage_received_total{pipeline=\"default\",stage=\"synthesizer\"}"]), 0);
  EXPECT_EQ((values["marionette_ws_clients{pipeline=\"default\"}"]), 0);
  EXPECT_EQ(values["marionette_up"], 1);
}

TEST(Daemon, ServesStaticFilesAndRefusesTraversal) {
  daemon_process d(test_config(json::array()));
  const auto index = http_get(d.port(), "/");
  EXPECT_EQ(index.status, 200u);
  EXPECT_EQ(index.headers.at("content-type"), "text/html; charset=utf-8");
  EXPECT_NE(index.body.find("<html"), std::string::npos);
  EXPECT_EQ(http_request(d.port(), "HEAD", "/").status, 200u);
  for (const char* target : {"/../config/default.json", "/../../etc/passwd", "/%2e%2e/config/default.json"}) {
    const std::string raw = raw_exchange(
        d.port(), std::string("GET ") + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw.rfind("HTTP/1.1 404 Not Found\r\n", 0), 0u) << target << ": " << raw;
    EXPECT_EQ(raw.find("\"server\""), std::string::npos) << target;
  }
  EXPECT_EQ(http_request(d.port(), "POST", "/index.html", "x").status, 405u);
  // HEAD of an API resource: the GET's headers, and nothing after them.
  const std::string head =
      raw_exchange(d.port(), "HEAD /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(head.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << head;
  EXPECT_EQ(head.find("\r\n\r\n") + 4, head.size()) << head;
  EXPECT_EQ(head.find("Content-Length: 0\r\n"), std::string::npos) << head;
}

TEST(Daemon, ErrorsHaveTheRightStatusAndBody) {
  json cfg = test_config(streaming_pipeline());
  cfg["server"]["max_body_bytes"] = 4096;
  daemon_process d(cfg);

  auto r = http_get(d.port(), "/api/nothing");
  EXPECT_EQ(r.status, 404u);
  EXPECT_EQ(r.json()["error"], "no such endpoint");
  EXPECT_EQ(r.json()["detail"], "/api/nothing");

  r = http_request(d.port(), "DELETE", "/api/health");
  EXPECT_EQ(r.status, 405u);
  EXPECT_EQ(r.headers.at("allow"), "GET");
  EXPECT_EQ(r.json()["error"], "method not allowed");

  r = http_request(d.port(), "POST", "/api/test/echo/a", std::string(5000, 'x'));
  EXPECT_EQ(r.status, 413u);
  EXPECT_EQ(r.json()["error"], "request body too large");
  EXPECT_EQ(r.json()["detail"], "the limit is 4096 bytes");

  r = http_request(d.port(), "POST", "/api/test/echo/a", "{\"x\": 1", {});
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.json()["error"], "invalid JSON");
  EXPECT_NE(r.json()["detail"].get<std::string>().find("parse error"), std::string::npos);

  r = http_request(d.port(), "POST", "/api/test/echo/a", "x=1",
                   {{"Content-Type", "application/x-www-form-urlencoded"}});
  EXPECT_EQ(r.status, 415u);
  EXPECT_EQ(r.json()["error"], "unsupported content type");

  r = http_request(d.port(), "POST", "/api/test/echo/a%20b", R"({"x": 1})");
  EXPECT_EQ(r.status, 201u);
  EXPECT_EQ(r.json()["name"], "a b");
  EXPECT_EQ(r.json()["body"]["x"], 1);

  const std::string big_header =
      "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + std::string(9000, 'a') + "\r\n\r\n";
  EXPECT_EQ(raw_exchange(d.port(), big_header).rfind("HTTP/1.1 431 ", 0), 0u);
  const std::string garbage = raw_exchange(d.port(), "NOT HTTP AT ALL\r\n\r\n");
  EXPECT_EQ(garbage.rfind("HTTP/1.1 400 Bad Request\r\n", 0), 0u) << garbage;
  EXPECT_NE(garbage.find("malformed HTTP request"), std::string::npos);
  // The daemon still serves after all of that.
  EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
}

TEST(Daemon, ApiTokenGuardsMutatingRequestsOnly) {
  json cfg = test_config(streaming_pipeline());
  cfg["server"]["api_token"] = "s3cret-token";
  daemon_process d(cfg);
  auto r = http_request(d.port(), "POST", "/api/test/echo/a", "{}");
  EXPECT_EQ(r.status, 401u);
  EXPECT_EQ(r.json()["error"], "missing or wrong API token");
  EXPECT_EQ(r.headers.at("www-authenticate"), "Bearer realm=\"marionette\"");
  EXPECT_EQ(
      http_request(d.port(), "POST", "/api/test/echo/a", "{}", {{"Authorization", "Bearer wrong-token!"}})
          .status,
      401u);
  EXPECT_EQ(
      http_request(d.port(), "POST", "/api/test/echo/a", "{}", {{"Authorization", "Bearer s3cret-token"}})
          .status,
      201u);
  EXPECT_EQ(http_get(d.port(), "/api/test/state").status, 200u);
  EXPECT_EQ(http_get(d.port(), "/api/pipeline").status, 200u);
}

TEST(Daemon, WebSocketSendsSkeletonThenPosesAndGestures) {
  daemon_process d(test_config(streaming_pipeline()));
  ws_client c(d.port(), "/ws");
  auto first = c.read_json(2000ms);
  ASSERT_TRUE(first);
  EXPECT_EQ((*first)["type"], "skeleton");
  ASSERT_EQ((*first)["bones"].size(), 3u);
  EXPECT_EQ((*first)["bones"][2]["name"], "head");
  EXPECT_EQ((*first)["bones"][2]["parent"], 1);

  uint64_t last_seq = 0;
  double last_t = -1;
  int poses = 0;
  bool gesture = false;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < deadline && (poses < 100 || !gesture)) {
    auto m = c.read_json(1000ms);
    ASSERT_TRUE(m);
    if ((*m)["type"] == "pose") {
      ++poses;
      EXPECT_GT((*m)["seq"].get<uint64_t>(), last_seq);
      EXPECT_GT((*m)["t"].get<double>(), last_t);
      last_seq = (*m)["seq"];
      last_t = (*m)["t"];
      ASSERT_EQ((*m)["q"]["head"].size(), 4u);
      EXPECT_EQ((*m)["root"], json({0, 1, 0}));
    } else if ((*m)["type"] == "gesture") {
      gesture = true;
      EXPECT_EQ((*m)["event"], "recognized");
      EXPECT_EQ((*m)["name"], "wave");
    }
  }
  EXPECT_GE(poses, 100);
  EXPECT_TRUE(gesture);
}

TEST(Daemon, WebSocketTopicsAndControlMessages) {
  daemon_process d(test_config(streaming_pipeline()));
  EXPECT_EQ(http_request(d.port(), "GET", "/ws?topics=video", "",
                         {{"Connection", "Upgrade"},
                          {"Upgrade", "websocket"},
                          {"Sec-WebSocket-Version", "13"},
                          {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="}})
                .status,
            400u);

  ws_client gestures_only(d.port(), "/ws?topics=gesture");
  ASSERT_TRUE(gestures_only.read_json(2000ms));  // skeleton
  for (int i = 0; i < 3; ++i) {
    auto m = gestures_only.read_json(2000ms);
    ASSERT_TRUE(m);
    EXPECT_EQ((*m)["type"], "gesture");
  }

  ws_client c(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(c.read_json(2000ms));
  c.send("not json");
  auto err = read_until(c, 2000ms, [](const json& m) { return m["type"] == "error"; });
  ASSERT_TRUE(err);
  EXPECT_EQ((*err)["error"], "invalid control message");
  c.send(R"({"type":"subscribe","topics":["gesture","motion"]})");
  auto ok = read_until(c, 2000ms, [](const json& m) { return m["type"] == "subscribed"; });
  ASSERT_TRUE(ok);
  EXPECT_EQ((*ok)["topics"], "gesture,motion");
  // After the switch, no pose follows: only gestures.
  for (int i = 0; i < 2; ++i) {
    auto m = c.read_json(2000ms);
    ASSERT_TRUE(m);
    EXPECT_EQ((*m)["type"], "gesture");
  }
}

namespace {

struct delivery {
  double share = 0;         // poses received / poses sent (from the seq range)
  double worst_gap_ms = 0;  // longest wait between two poses
  uint64_t received = 0;
};

// Reads poses for `span` and measures what arrived.
delivery measure(ws_client& c, std::chrono::milliseconds span) {
  delivery d;
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  uint64_t first_seq = 0, last_seq = 0;
  while (std::chrono::steady_clock::now() - t0 < span) {
    auto m = c.read_json(1000ms);
    if (!m) break;
    const auto now = std::chrono::steady_clock::now();
    d.worst_gap_ms = std::max(d.worst_gap_ms, std::chrono::duration<double, std::milli>(now - last).count());
    last = now;
    if (!first_seq) first_seq = (*m)["seq"];
    last_seq = (*m)["seq"];
    ++d.received;
  }
  if (last_seq >= first_seq && first_seq)
    d.share = static_cast<double>(d.received) / static_cast<double>(last_seq - first_seq + 1);
  return d;
}

}  // namespace

TEST(Daemon, AClientThatStopsReadingDoesNotSlowAnother) {
  json cfg = test_config(streaming_pipeline(500));
  cfg["server"]["websocket"] = {{"stall_timeout", 1.0}, {"send_buffer", 4096}};
  daemon_process d(cfg);
  ws_client good(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(good.read_json(2000ms));

  // First alone, then with a client that connects and never reads again: the reading client's
  // delivery must not change (measured against itself, so a busy machine does not fail it).
  const delivery alone = measure(good, 1500ms);
  ws_client stalled(d.port(), "/ws", 4096);
  const delivery beside = measure(good, 2500ms);
  std::printf("reading client alone: %llu poses, %.1f%% delivered, worst gap %.1f ms\n",
              static_cast<unsigned long long>(alone.received), alone.share * 100, alone.worst_gap_ms);
  std::printf("reading client beside a stalled one: %llu poses, %.1f%% delivered, worst gap %.1f ms\n",
              static_cast<unsigned long long>(beside.received), beside.share * 100, beside.worst_gap_ms);
  EXPECT_GT(alone.share, 0.5);
  EXPECT_GT(beside.share, alone.share - 0.05);
  EXPECT_LT(beside.worst_gap_ms, 250);

  // The stalled client was cut off by the stall timeout, and counted.
  const json p = http_get(d.port(), "/api/pipeline").json();
  std::printf("stalled client: closed %llu time(s), %llu poses replaced while clients lagged\n",
              static_cast<unsigned long long>(p["clients"]["stalled_closed"].get<uint64_t>()),
              static_cast<unsigned long long>(p["clients"]["poses_replaced"].get<uint64_t>()));
  EXPECT_EQ(p["clients"]["stalled_closed"], 1);
  EXPECT_EQ(p["clients"]["connected"], 1);
}

TEST(Daemon, ASlowReaderStaysConnectedAndDoesNotSlowAnother) {
  json cfg = test_config(streaming_pipeline(200));
  cfg["server"]["websocket"] = {{"send_buffer", 4096}};
  daemon_process d(cfg);
  ws_client good(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(good.read_json(2000ms));
  const delivery alone = measure(good, 1500ms);

  // A client that takes one message every 50 ms (20 a second, a tenth of the rate) reads on
  // beside it, through small socket buffers that fill in a fraction of a second.
  std::atomic<bool> done{false};
  std::atomic<uint64_t> slow_read{0}, slow_last_seq{0};
  std::thread slow_reader([&] {
    ws_client slow(d.port(), "/ws?topics=pose", 4096);
    while (!done) {
      auto m = slow.read_json(1000ms);
      if (!m) break;
      if (m->contains("seq")) slow_last_seq = (*m)["seq"].get<uint64_t>();
      ++slow_read;
      std::this_thread::sleep_for(50ms);
    }
  });
  std::this_thread::sleep_for(500ms);
  const delivery beside = measure(good, 2500ms);
  const uint64_t good_seq = good.read_json(1000ms).value_or(json::object()).value("seq", uint64_t{0});
  const uint64_t slow_seq = slow_last_seq;
  done = true;
  slow_reader.join();
  std::printf(
      "reading client alone: %.1f%% delivered, worst gap %.1f ms; beside a slow reader: %.1f%%, %.1f ms\n",
      alone.share * 100, alone.worst_gap_ms, beside.share * 100, beside.worst_gap_ms);
  std::printf(
      "slow reader: %llu messages, its newest pose %lld behind the reading client's (held in the socket "
      "buffers)\n",
      static_cast<unsigned long long>(slow_read.load()),
      static_cast<long long>(good_seq) - static_cast<long long>(slow_seq));
  EXPECT_GT(alone.share, 0.5);
  EXPECT_GT(beside.share, alone.share - 0.05);
  EXPECT_LT(beside.worst_gap_ms, 250);
  // The slow reader keeps being served (it drains, so it is not cut off as stalled), and the
  // daemon replaces the poses it cannot take yet instead of queueing them.
  EXPECT_GT(slow_read.load(), 20u);
  const json p = http_get(d.port(), "/api/pipeline").json();
  std::printf("clients: %s\n", p["clients"].dump().c_str());
  EXPECT_EQ(p["clients"]["stalled_closed"], 0);
  EXPECT_GT(p["clients"]["poses_replaced"].get<uint64_t>(), 0u);
}

TEST(Daemon, ConnectionsThatComeAndGoDoNotSlowAReader) {
  json cfg = test_config(streaming_pipeline(200));
  daemon_process d(cfg);
  ws_client good(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(good.read_json(2000ms));
  const delivery alone = measure(good, 1500ms);

  // Two threads connect, read the skeleton and close, over and over.
  std::atomic<bool> done{false};
  std::atomic<uint64_t> churned{0}, failed{0};
  std::vector<std::thread> churn;
  for (int i = 0; i < 2; ++i)
    churn.emplace_back([&] {
      while (!done) {
        try {
          ws_client c(d.port(), "/ws");
          if (c.read_json(2000ms))
            ++churned;
          else
            ++failed;
        } catch (const std::exception&) {
          ++failed;
        }
      }
    });
  std::this_thread::sleep_for(300ms);
  const delivery beside = measure(good, 2500ms);
  done = true;
  for (auto& t : churn) t.join();
  std::printf(
      "reading client alone: %.1f%% delivered, worst gap %.1f ms; beside %llu connections that came and "
      "went: %.1f%%, %.1f ms\n",
      alone.share * 100, alone.worst_gap_ms, static_cast<unsigned long long>(churned.load()),
      beside.share * 100, beside.worst_gap_ms);
  EXPECT_GT(churned.load(), 20u);
  EXPECT_EQ(failed.load(), 0u);
  EXPECT_GT(alone.share, 0.5);
  EXPECT_GT(beside.share, alone.share - 0.10);
  EXPECT_LT(beside.worst_gap_ms, 250);
  // Every churned connection is gone again.
  EXPECT_TRUE(eventually(
      [&] { return http_get(d.port(), "/api/pipeline").json()["clients"]["connected"] == 1; }, 3000ms));
}

TEST(Daemon, StopsCleanlyOnSigtermWithinTwoSeconds) {
  daemon_process d(test_config(streaming_pipeline()));
  ws_client c(d.port(), "/ws");
  ASSERT_TRUE(c.read_json(2000ms));
  std::chrono::milliseconds took{};
  EXPECT_EQ(d.stop(SIGTERM, 5000ms, &took), 0);
  EXPECT_LT(took.count(), 2000);
  // The client was told the server is going away.
  while (c.read(1000ms)) {
  }
  EXPECT_EQ(c.close_code(), 1001u);
  EXPECT_NE(d.stderr_text().find("pipeline stopped"), std::string::npos);
}

TEST(Daemon, SigintStopsItToo) {
  daemon_process d(test_config(streaming_pipeline()));
  EXPECT_EQ(d.stop(SIGINT, 5000ms), 0);
}

TEST(Daemon, BadConfigStopsStartUpNamingFileAndField) {
  daemon_process ok(test_config(json::array()));  // to get a temp dir
  const auto path = ok.dir() / "bad.json";
  std::ofstream(path) << R"({"server": {"port": "eighty"}})";
  const auto r = run_marionette({"serve", "--config", path.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path.string() + ": server.port: expected integer, got string"), std::string::npos)
      << r.err;
}

TEST(Daemon, AMissingOrMisconfiguredStageStopsStartUp) {
  daemon_process ok(test_config(json::array()));
  const auto path = ok.dir() / "stage.json";
  json cfg = test_config(json::array({{{"id", "sensor"}, {"stage", "sensor.nowhere"}}}));
  std::ofstream(path) << cfg.dump();
  auto r = run_marionette({"serve", "--config", path.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path.string() + ": pipeline[0] (stage \"sensor\", sensor.nowhere): not_found"),
            std::string::npos)
      << r.err;

  cfg = test_config(streaming_pipeline());
  cfg["pipeline"][1]["params"]["gesture_every"] = -1;
  std::ofstream(path) << cfg.dump();
  r = run_marionette({"serve", "--config", path.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(path.string() + ": pipeline[1] (stage \"synthesizer\", test.poser): bad_params: "
                                       "pipeline[1].params.gesture_every: must be >= 0, got -1"),
            std::string::npos)
      << r.err;
}

TEST(Daemon, BrokenModulesAreListedWithTheirStatus) {
  json cfg = test_config(streaming_pipeline());
  cfg["plugin_dirs"].push_back(std::string(MARIONETTE_BINARY_DIR) + "/tests/broken-plugins");
  daemon_process d(cfg);
  const json plugins = http_get(d.port(), "/api/plugins").json();
  std::map<std::string, std::string> status;
  for (const auto& m : plugins["modules"])
    status[std::filesystem::path(m["origin"].get<std::string>()).filename().string()] = m["status"];
  EXPECT_EQ(status["broken_no_entry.so"], "missing_entry");
  EXPECT_EQ(status["broken_newer_minor.so"], "incompatible_abi");
  EXPECT_EQ(status["broken_other_major.so"], "incompatible_abi");
  EXPECT_EQ(status["broken_init_fails.so"], "init_failed");
  EXPECT_EQ(status["broken_no_factory.so"], "no_factory");
  EXPECT_EQ(status["marionette_test_stages.so"], "ok");
}

TEST(Daemon, ConnectionCapRefusesTheExtraConnection) {
  json cfg = test_config(json::array());
  cfg["server"]["max_connections"] = 3;
  daemon_process d(cfg);
  std::vector<std::unique_ptr<ws_client>> held;
  for (int i = 0; i < 3; ++i) {
    held.push_back(std::make_unique<ws_client>(d.port(), "/ws"));
    ASSERT_TRUE(held.back()->read_json(2000ms));
  }
  const std::string r = raw_exchange(d.port(), "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_EQ(r.rfind("HTTP/1.1 503 Service Unavailable\r\n", 0), 0u) << r;
  held.pop_back();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
}

TEST(Daemon, ASlowlorisClientIsCutOffWhileOthersAreServed) {
  json cfg = test_config(json::array());
  cfg["server"]["read_timeout"] = 1.0;
  daemon_process d(cfg);
  const auto t0 = std::chrono::steady_clock::now();
  std::thread slow([&] {
    // Half a request header, then silence: the server must close it after the read timeout.
    const std::string got =
        raw_exchange(d.port(), "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ", 5000ms);
    EXPECT_TRUE(got.empty()) << got;
  });
  for (int i = 0; i < 5; ++i) EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
  slow.join();
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(took, 0.9);
  EXPECT_LT(took, 3.0);
  const std::string metrics = http_get(d.port(), "/metrics").body;
  EXPECT_NE(metrics.find("marionette_http_timeouts_total 1\n"), std::string::npos);
}
