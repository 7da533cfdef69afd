// Faults against the real daemon with the real recognizer and synthesizer: kill -9 in the middle
// of a stream of template and mapping writes loses no acknowledged write and leaves no
// half-written file; a WebSocket client sending an oversized frame or invalid UTF-8 is closed with
// the right code while another client keeps receiving poses; each bad WebSocket or HTTP client is
// counted in /metrics by reason and logged at warn level naming it, and a flood of them writes a
// bounded number of lines.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>

#include <fstream>
#include <map>
#include <mutex>
#include <random>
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

// The demo's real chain: recorded samples replayed in real time through fusion, recognizer and
// synthesizer, with the real plugin modules.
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

// Two real examples of the demo's first class, cut short so that a write is a few kB.
json template_examples() {
  std::ifstream in(source_dir + "/data/demo/templates.json");
  const json exported = json::parse(in);
  json examples = json::array();
  for (int i = 0; i < 2; ++i) {
    const json& e = exported["classes"][0]["examples"][i];
    json rows = json::array(), t = json::array();
    for (size_t r = 0; r < 40 && r < e["features"].size(); ++r) {
      rows.push_back(e["features"][r]);
      t.push_back(e["t"][r]);
    }
    examples.push_back({{"features", rows}, {"t", t}});
  }
  return examples;
}

json mapping_body(const std::string& id, double alpha) {
  return {{"id", id},       {"mode", "gesture"},      {"gesture", "digit0"},
          {"clip", "walk"}, {"joints", {"rightLeg"}}, {"operation", "blend"},
          {"alpha", alpha}, {"components", 1}};
}

// What a resource should be after a restart: absent, or present (mappings: with this alpha).
struct resource_state {
  bool present = false;
  double alpha = 0;
  bool operator==(const resource_state& o) const {
    return present == o.present && (!present || std::abs(alpha - o.alpha) < 1e-12);
  }
};

// The writes acknowledged so far, and the one that was in flight when the daemon died (which may
// or may not have been applied).
struct write_log {
  std::mutex mutex;
  std::map<std::string, resource_state> acked;  // "mapping/m3", "template/t4"
  std::string in_flight;
  resource_state in_flight_state;
  uint64_t acknowledged = 0, failed = 0;
};

// Writes until the daemon stops answering: creates, updates and deletes of mappings, creates and
// deletes of templates, each recorded when the daemon acknowledges it with 2xx.
void stream_writes(uint16_t port, write_log& log, uint64_t& next_id, const json& examples,
                   std::mt19937& rng) {
  for (;;) {
    std::string key, method, target, body;
    resource_state after;
    {
      std::lock_guard lock(log.mutex);
      std::vector<std::string> mappings, templates;
      for (const auto& [k, s] : log.acked)
        if (s.present) (k.rfind("mapping/", 0) == 0 ? mappings : templates).push_back(k);
      const int op = static_cast<int>(rng() % 6);
      const uint64_t n = next_id++;
      if (op == 0 || mappings.empty()) {
        key = "mapping/m" + std::to_string(n);
        after = {true, 0.5};
        method = "POST", target = "/api/mappings", body = mapping_body("m" + std::to_string(n), 0.5).dump();
      } else if (op == 1 || op == 2) {
        key = mappings[rng() % mappings.size()];
        after = {true, static_cast<double>(n % 1000 + 1) / 1000.0};  // a value not seen before on it
        method = "PUT", target = "/api/" + key.substr(0, 7) + "s/" + key.substr(8);
        body = mapping_body(key.substr(8), after.alpha).dump();
      } else if (op == 3) {
        key = mappings[rng() % mappings.size()];
        method = "DELETE", target = "/api/mappings/" + key.substr(8);
      } else if ((op == 4 && templates.size() < 32) || templates.empty()) {
        // Bounded, so that a fast machine's thousands of writes stay under limits.classes (64).
        key = "template/t" + std::to_string(n);
        after = {true, 0};
        method = "POST", target = "/api/templates";
        body = json{{"name", "t" + std::to_string(n)}, {"examples", examples}}.dump();
      } else {
        key = templates[rng() % templates.size()];
        method = "DELETE", target = "/api/templates/" + key.substr(9);
      }
      log.in_flight = key;
      log.in_flight_state = after;
    }
    http_result r;
    try {
      r = http_request(port, method, target, body);
    } catch (const std::exception&) {
      std::lock_guard lock(log.mutex);
      ++log.failed;
      return;  // the daemon is gone; the write stays in flight
    }
    std::lock_guard lock(log.mutex);
    if (r.status / 100 != 2) {
      ADD_FAILURE() << method << " " << target << " refused: " << r.status << " " << r.body;
      return;
    }
    log.acked[key] = after;
    log.in_flight.clear();
    ++log.acknowledged;
  }
}

// What the daemon serves after a restart, for every resource the log knows.
std::map<std::string, resource_state> served_state(uint16_t port) {
  std::map<std::string, resource_state> out;
  const json mappings = http_get(port, "/api/mappings").json();
  for (const json& m : mappings["mappings"])
    out["mapping/" + m["id"].get<std::string>()] = {true, m["alpha"].get<double>()};
  const json templates = http_get(port, "/api/templates").json();
  for (const json& t : templates["templates"]) out["template/" + t["name"].get<std::string>()] = {true, 0};
  return out;
}

// Checks the restarted daemon against the log, then takes what it serves as the new truth (the
// write in flight at the kill may have landed or not; both are right).
void check_nothing_acknowledged_was_lost(uint16_t port, write_log& log, int round) {
  const auto served = served_state(port);
  std::lock_guard lock(log.mutex);
  for (const auto& [key, expected] : log.acked) {
    const auto it = served.find(key);
    const resource_state actual = it == served.end() ? resource_state{} : it->second;
    if (key == log.in_flight && actual == log.in_flight_state) continue;
    EXPECT_EQ(actual.present, expected.present) << key << " after restart " << round;
    if (actual.present && expected.present) {
      EXPECT_DOUBLE_EQ(actual.alpha, expected.alpha) << key;
    }
  }
  for (const auto& [key, state] : served) {
    if (!log.acked.count(key) && key != log.in_flight) ADD_FAILURE() << key << " was never written";
  }
  log.acked.clear();
  for (const auto& [key, state] : served) log.acked[key] = state;
  if (!log.in_flight.empty() && !served.count(log.in_flight)) log.acked[log.in_flight] = {};
  log.in_flight.clear();
}

// Every file in the data dir is whole: JSON parses, BVH has its header; temp files are counted.
struct data_dir_scan {
  int files = 0;
  std::vector<std::string> temp_files;  // names only
};
data_dir_scan scan_data_dir(const fs::path& dir) {
  data_dir_scan scan;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    if (name.rfind('.', 0) == 0 && name.find(".tmp.") != std::string::npos) {
      scan.temp_files.push_back(name);
      continue;
    }
    ++scan.files;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    if (entry.path().extension() == ".json")
      EXPECT_TRUE(json::accept(text.str())) << entry.path() << " is not whole JSON";
    else if (entry.path().extension() == ".bvh")
      EXPECT_EQ(text.str().rfind("HIERARCHY", 0), 0u) << entry.path();
    else
      ADD_FAILURE() << "unexpected file in the data dir: " << entry.path();
  }
  return scan;
}

}  // namespace

TEST(Fault, KillNineDuringWritesLosesNothingAcknowledged) {
  const fs::path data = fs::temp_directory_path() / ("marionette-fault-" + std::to_string(::getpid()));
  fs::remove_all(data);
  const json cfg = real_chain_config();
  const json examples = template_examples();
  write_log log;
  uint64_t next_id = 1;
  std::mt19937 rng(20261213);
  std::set<std::string> killed_pids;
  const auto started = std::chrono::steady_clock::now();
  int rounds = 0;
  // Bounded: at most 30 kills and about 15 s, whichever comes first.
  while (rounds < 30 && std::chrono::steady_clock::now() - started < 15s) {
    daemon_process d(cfg, {"--data-dir", data.string()});
    check_nothing_acknowledged_was_lost(d.port(), log, rounds);
    scan_data_dir(data);
    std::thread writer([&] { stream_writes(d.port(), log, next_id, examples, rng); });
    // A random moment: after 30 to 400 ms of writes.
    std::this_thread::sleep_for(std::chrono::milliseconds(30 + rng() % 370));
    killed_pids.insert(std::to_string(d.pid()));
    EXPECT_EQ(d.stop(SIGKILL, 5000ms), 128 + SIGKILL);
    writer.join();
    ++rounds;
  }
  daemon_process last(cfg, {"--data-dir", data.string()});
  check_nothing_acknowledged_was_lost(last.port(), log, rounds);
  const std::string last_pid = std::to_string(last.pid());
  EXPECT_EQ(last.stop(SIGTERM, 10000ms), 0);
  const data_dir_scan scan = scan_data_dir(data);
  std::printf("%d kills, %llu writes acknowledged, %zu files whole, %zu temp files left by killed daemons\n",
              rounds, static_cast<unsigned long long>(log.acknowledged), static_cast<size_t>(scan.files),
              scan.temp_files.size());
  EXPECT_GE(rounds, 5);  // even on a slow sanitizer build
  EXPECT_GT(log.acknowledged, 20u);
  // A temp file can only be one a killed daemon had not yet renamed; a daemon that stopped
  // cleanly leaves none.
  for (const auto& name : scan.temp_files)
    EXPECT_EQ(name.find(".tmp." + last_pid + "."), std::string::npos) << name;
  fs::remove_all(data);
}

namespace {

// A source at 100 Hz into the test poser: poses to watch while another client misbehaves.
json test_stream_config() {
  json cfg = test_config(
      json::array({{{"id", "sensor"}, {"stage", "test.source"}, {"params", {{"rate_hz", 100}}}},
                   {{"id", "synthesizer"}, {"stage", "test.poser"}, {"params", json::object()}}}));
  return cfg;
}

// Poses keep coming to a bystander: n of them within a generous bound.
bool receives_poses(ws_client& c, int n) {
  for (int i = 0; i < n; ++i)
    if (!read_until(c, 3000ms, [](const json& m) { return m["type"] == "pose"; })) return false;
  return true;
}

double ws_fault_count(uint16_t port, const std::string& reason) {
  return metric_value(http_get(port, "/metrics").body, "marionette_ws_client_faults_total",
                      {"pipeline=\"default\"", "reason=\"" + reason + "\""})
      .value_or(-1);
}

double http_fault_count(uint16_t port, const std::string& reason) {
  return metric_value(http_get(port, "/metrics").body, "marionette_http_request_faults_total",
                      {"reason=\"" + reason + "\""})
      .value_or(-1);
}

// The daemon's warn lines that contain `needle`.
std::vector<std::string> warn_lines(const daemon_process& d, const std::string& needle) {
  std::vector<std::string> out;
  std::istringstream lines(d.stderr_text());
  for (std::string line; std::getline(lines, line);)
    if (line.find("[warning]") != std::string::npos && line.find(needle) != std::string::npos)
      out.push_back(line);
  return out;
}

// The "address:port" the daemon sees for a client's socket.
std::string peer_name(boost::asio::ip::tcp::socket& s) {
  const auto e = s.local_endpoint();
  return e.address().to_string() + ":" + std::to_string(e.port());
}

}  // namespace

TEST(Fault, AHundredMegabyteFrameIsClosedWith1009WhileOthersAreServed) {
  daemon_process d(test_stream_config());
  ws_client bystander(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(bystander.read_json(3000ms));  // skeleton
  ws_client big(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(big.read_json(3000ms));
  // Named while connected: once the close frame is read the client may have closed its socket.
  const std::string big_peer = peer_name(big.socket());
  // A masked text frame header announcing 100 MB, then the first 64 kB of it.
  const uint64_t length = 100ull * 1024 * 1024;
  std::string frame = {'\x81', '\xff'};
  for (int shift = 56; shift >= 0; shift -= 8) frame.push_back(static_cast<char>((length >> shift) & 0xff));
  frame += std::string("\x01\x02\x03\x04", 4) + std::string(64 * 1024, 'a');
  timeval send_timeout{5, 0};
  ::setsockopt(big.socket().native_handle(), SOL_SOCKET, SO_SNDTIMEO, &send_timeout, sizeof send_timeout);
  boost::system::error_code ec;
  boost::asio::write(big.socket(), boost::asio::buffer(frame), ec);
  // The daemon answers with a close frame 1009 (message too big) without reading the rest.
  while (big.read(3000ms)) {
  }
  ASSERT_TRUE(big.close_code());
  EXPECT_EQ(*big.close_code(), 1009u);
  // The rest of the 100 MB: discarded or refused by the daemon, bounded by the send timeout.
  const std::string chunk(1024 * 1024, 'a');
  for (int i = 0; i < 100 && !ec; ++i) boost::asio::write(big.socket(), boost::asio::buffer(chunk), ec);
  EXPECT_TRUE(receives_poses(bystander, 20));
  EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
  // Counted by reason, and one warn line that names the client.
  EXPECT_TRUE(eventually([&] { return ws_fault_count(d.port(), "message_too_big") == 1; }));
  EXPECT_EQ(ws_fault_count(d.port(), "invalid_utf8"), 0);
  const auto lines = warn_lines(d, "message_too_big");
  ASSERT_EQ(lines.size(), 1u) << d.stderr_text();
  EXPECT_NE(lines[0].find("WebSocket client " + big_peer + " closed"), std::string::npos) << lines[0];
}

TEST(Fault, InvalidUtf8IsClosedWith1007WhileOthersAreServed) {
  daemon_process d(test_stream_config());
  ws_client bystander(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(bystander.read_json(3000ms));
  ws_client bad(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(bad.read_json(3000ms));
  bad.send("{\"type\":\"ping\",\"t\":\"\xc3\x28\"}");  // 0xC3 0x28 is not UTF-8
  while (bad.read(3000ms)) {
  }
  ASSERT_TRUE(bad.close_code());
  EXPECT_EQ(*bad.close_code(), 1007u);
  EXPECT_TRUE(receives_poses(bystander, 20));
  EXPECT_TRUE(eventually([&] { return ws_fault_count(d.port(), "invalid_utf8") == 1; }));
  EXPECT_EQ(ws_fault_count(d.port(), "message_too_big"), 0);
  EXPECT_EQ(warn_lines(d, "invalid_utf8").size(), 1u) << d.stderr_text();
  // And a well-formed client after it is served as usual.
  ws_client next(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(next.read_json(3000ms));
  EXPECT_TRUE(receives_poses(next, 5));
}

TEST(Fault, AFloodOfBadClientsIsCountedInFullAndLoggedInAFewLines) {
  daemon_process d(test_stream_config());
  ws_client bystander(d.port(), "/ws?topics=pose");
  ASSERT_TRUE(bystander.read_json(3000ms));
  // 40 clients, one after the other, each closed with 1007; the bystander is read in between so
  // its socket never fills.
  constexpr int flood = 40;
  for (int i = 0; i < flood; ++i) {
    ws_client bad(d.port(), "/ws?topics=gesture");
    ASSERT_TRUE(bad.read_json(3000ms));
    bad.send("\xff\xfe");
    while (bad.read(3000ms)) {
    }
    ASSERT_TRUE(bad.close_code()) << i;
    EXPECT_EQ(*bad.close_code(), 1007u);
    if (i % 10 == 9) {
      EXPECT_TRUE(receives_poses(bystander, 2)) << i;
    }
  }
  EXPECT_TRUE(eventually([&] { return ws_fault_count(d.port(), "invalid_utf8") == flood; }));
  // The first 10 faults of a kind are logged, then one line per 10 s: well within a minute of
  // the flood, at most 10 + 6 lines.
  const size_t lines = warn_lines(d, "invalid_utf8").size();
  EXPECT_GE(lines, 10u);
  EXPECT_LE(lines, 16u);
  EXPECT_TRUE(receives_poses(bystander, 10));
}

TEST(Fault, SlowOverlongAndMalformedHttpRequestsAreCountedAndLoggedWhileOthersAreServed) {
  json cfg = test_config(json::array());
  cfg["server"]["read_timeout"] = 1.0;
  cfg["server"]["max_header_bytes"] = 4096;
  cfg["server"]["max_body_bytes"] = 1024;
  daemon_process d(cfg);
  for (const char* reason : {"read_timeout", "header_too_large", "body_too_large", "malformed"})
    EXPECT_EQ(http_fault_count(d.port(), reason), 0) << reason;
  // A slowloris client: half a header, then silence. Others are served while it hangs on.
  boost::asio::io_context ioc;
  boost::asio::ip::tcp::socket slow(ioc);
  slow.connect({boost::asio::ip::make_address("127.0.0.1"), d.port()});
  boost::asio::write(
      slow, boost::asio::buffer(std::string("GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ")));
  const std::string slow_peer = peer_name(slow);
  // And an idle keep-alive connection, which times out too but is no fault.
  boost::asio::ip::tcp::socket idle(ioc);
  idle.connect({boost::asio::ip::make_address("127.0.0.1"), d.port()});
  for (int i = 0; i < 5; ++i) EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
  EXPECT_EQ(raw_exchange(d.port(),
                         "GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + std::string(8192, 'a') + "\r\n\r\n")
                .rfind("HTTP/1.1 431 ", 0),
            0u);
  const std::string body(4096, ' ');
  EXPECT_EQ(
      http_request(d.port(), "POST", "/api/templates", body, {{"Content-Type", "application/json"}}).status,
      413u);
  EXPECT_EQ(raw_exchange(d.port(), "NOT HTTP AT ALL\r\n\r\n").rfind("HTTP/1.1 400 ", 0), 0u);
  EXPECT_TRUE(eventually([&] { return http_fault_count(d.port(), "read_timeout") == 1; }, 10000ms));
  EXPECT_EQ(http_fault_count(d.port(), "header_too_large"), 1);
  EXPECT_EQ(http_fault_count(d.port(), "body_too_large"), 1);
  EXPECT_EQ(http_fault_count(d.port(), "malformed"), 1);
  // Both connections were closed by the read timeout; only the slow one is a fault.
  for (auto* s : {&slow, &idle}) {
    timeval receive_timeout{10, 0};
    ::setsockopt(s->native_handle(), SOL_SOCKET, SO_RCVTIMEO, &receive_timeout, sizeof receive_timeout);
    char byte;
    boost::system::error_code ec;
    EXPECT_EQ(s->read_some(boost::asio::buffer(&byte, 1), ec), 0u);
    EXPECT_EQ(ec, boost::asio::error::eof);
  }
  EXPECT_NE(http_get(d.port(), "/metrics").body.find("marionette_http_timeouts_total 2\n"),
            std::string::npos);
  EXPECT_EQ(http_fault_count(d.port(), "read_timeout"), 1);
  const auto slow_lines = warn_lines(d, "read_timeout");
  ASSERT_EQ(slow_lines.size(), 1u) << d.stderr_text();
  EXPECT_NE(slow_lines[0].find("HTTP client " + slow_peer + ": read_timeout"), std::string::npos)
      << slow_lines[0];
  for (const char* reason : {"header_too_large", "body_too_large", "malformed"})
    EXPECT_EQ(warn_lines(d, reason).size(), 1u) << reason << "\n" << d.stderr_text();
  EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
}

TEST(Fault, ASensorThatDisconnectsMidLineIsCountedAndTheNextConnectionIsRead) {
  daemon_process d(
      plugin_config(json::array({{{"id", "sensor"},
                                  {"stage", "sensor.tcp"},
                                  {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}}})));
  const uint16_t sensor_port = logged_sensor_port(d);
  ws_client ws(d.port(), "/ws?topics=imu");
  ASSERT_TRUE(ws.read_json(10s));  // skeleton
  const std::string header = "t,gx,gy,gz,ax,ay,az,mx,my,mz\n";
  const auto line = [](double t) {
    char text[128];
    std::snprintf(text, sizeof text, "%.3f,0.01,-0.02,0.03,0.1,0.2,9.8,20,0,-40\n", t);
    return std::string(text);
  };
  const auto sensor_value = [&](const std::string& name) {
    return stage_value(pipeline_stage(d.port(), "sensor"), name);
  };
  boost::asio::io_context ioc;
  {
    boost::asio::ip::tcp::socket s(ioc);
    s.connect({boost::asio::ip::make_address("127.0.0.1"), sensor_port});
    // Three whole samples, then the connection drops in the middle of the fourth.
    boost::asio::write(
        s, boost::asio::buffer(header + line(0.01) + line(0.02) + line(0.03) + "0.040,0.01,-0.0"));
  }
  EXPECT_TRUE(
      eventually([&] { return sensor_value("dropped.malformed") >= 1 && sensor_value("emitted") >= 3; }));
  EXPECT_EQ(sensor_value("dropped.malformed"), 1);
  EXPECT_EQ(sensor_value("emitted"), 3);
  // The next connection starts clean: its samples all arrive, the first one whole.
  boost::asio::ip::tcp::socket s(ioc);
  s.connect({boost::asio::ip::make_address("127.0.0.1"), sensor_port});
  boost::asio::write(s, boost::asio::buffer(header + line(0.05) + line(0.06) + line(0.07)));
  EXPECT_TRUE(eventually([&] { return sensor_value("emitted") >= 6; }));
  EXPECT_EQ(sensor_value("emitted"), 6);
  EXPECT_EQ(sensor_value("dropped.malformed"), 1);
  auto last = read_until(ws, 10000ms, [](const json& m) { return m["type"] == "imu" && m["t"] == 0.07; });
  EXPECT_TRUE(last);
  EXPECT_EQ(http_get(d.port(), "/api/health").status, 200u);
}
