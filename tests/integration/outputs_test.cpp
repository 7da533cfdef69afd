// Outputs of the real daemon with the real stage modules: binary poses on /ws equal to the JSON
// ones, pose recordings over REST with their BVH export accepted by the synthesizer's own BVH
// loader, a sensor recording replayed twice recording the same poses, every registered route
// documented in api/openapi.yaml, the document served at /api/openapi.yaml, and each example in
// it valid against its schema (with the daemon's own JSON Schema validator).
#include <signal.h>
#include <sys/socket.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "config/json_schema.hpp"
#include "mosquitto_broker.hpp"
#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

#include <gtest/gtest.h>

namespace outputs_it {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace fs = std::filesystem;
using marionette::testing::daemon_process;
using marionette::testing::http_get;
using marionette::testing::http_request;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string source_dir = MARIONETTE_SOURCE_DIR;

// The demo's chain on the real modules: the bundled digits recording replayed, fusion,
// recognizer with the demo's templates, synthesizer with the bundled clips; plus `extra` stages.
json demo_pipeline(const json& replay_params, const json& extra = json::array()) {
  json stages = {
      {{"id", "sensor"}, {"stage", "sensor.replay"}, {"params", replay_params}},
      {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
      {{"id", "recognizer"}, {"stage", "recognizer.dtw"}, {"params", json::object()}},
      // No idle frames from the host clock: every pose comes from a sensor sample.
      {{"id", "synthesizer"},
       {"stage", "synthesizer.ica"},
       {"params", {{"clips_dir", source_dir + "/data/clips"}, {"idle_after", 10}, {"tick_interval", 1}}}}};
  for (const auto& s : extra) stages.push_back(s);
  return stages;
}

json real_config(const json& pipelines_or_stages, bool several = false) {
  json cfg = {{"server", {{"bind", "127.0.0.1"}, {"port", 0}}},
              {"plugin_dirs", {std::string(MARIONETTE_BINARY_DIR) + "/plugins"}}};
  cfg[several ? "pipelines" : "pipeline"] = pipelines_or_stages;
  return cfg;
}

json replay_realtime() {
  return {{"file", source_dir + "/data/demo/digits-replay.csv"}, {"loop", true}, {"rate", "realtime"}};
}

// A WebSocket client that tells text from binary messages.
class ws_reader {
 public:
  ws_reader(uint16_t port, const std::string& target) : ws_(ioc_) {
    ws_.next_layer().connect({asio::ip::make_address("127.0.0.1"), port});
    ws_.handshake("127.0.0.1:" + std::to_string(port), target);
  }
  struct message {
    bool binary = false;
    std::string bytes;
  };
  std::optional<message> read(std::chrono::milliseconds timeout) {
    timeval tv{};
    tv.tv_sec = static_cast<time_t>(timeout.count() / 1000);
    tv.tv_usec = static_cast<suseconds_t>((timeout.count() % 1000) * 1000);
    ::setsockopt(ws_.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    beast::flat_buffer buffer;
    beast::error_code ec;
    ws_.read(buffer, ec);
    if (ec) return std::nullopt;
    return message{ws_.got_binary(), beast::buffers_to_string(buffer.data())};
  }

 private:
  asio::io_context ioc_;
  beast::websocket::stream<asio::ip::tcp::socket> ws_;
};

// The MPOS layout read here by hand from docs/outputs.md, independently of the daemon's codec.
struct mpos_frame {
  uint64_t seq = 0;
  double t = 0;
  float root[3]{};
  std::vector<std::array<float, 4>> q;
};

template <class T>
T read_le(const std::string& b, size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof v);  // the test machines are little-endian
  return v;
}

std::optional<mpos_frame> read_mpos(const std::string& b) {
  if (b.size() < 36 || b.compare(0, 4, "MPOS") != 0 || read_le<uint16_t>(b, 4) != 1) return std::nullopt;
  const uint16_t n = read_le<uint16_t>(b, 6);
  if (b.size() != 36u + 16u * n) return std::nullopt;
  mpos_frame f;
  f.seq = read_le<uint64_t>(b, 8);
  f.t = read_le<double>(b, 16);
  for (int k = 0; k < 3; ++k) f.root[k] = read_le<float>(b, 24 + 4 * k);
  for (size_t i = 0; i < n; ++i)
    f.q.push_back({read_le<float>(b, 36 + 16 * i), read_le<float>(b, 40 + 16 * i),
                   read_le<float>(b, 44 + 16 * i), read_le<float>(b, 48 + 16 * i)});
  return f;
}

// Polls fn until it returns true or the deadline passes.
template <class Fn>
bool eventually(Fn fn, std::chrono::milliseconds within = 20s) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fn()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return fn();
}

json stage_of(const json& pipeline, const std::string& id) {
  for (const auto& s : pipeline["stages"])
    if (s["id"] == id) return s;
  return json();
}

TEST(Outputs, BinaryPosesOnTheStreamEqualTheJsonOnes) {
  daemon_process d(real_config(demo_pipeline(replay_realtime())));
  ws_reader as_json(d.port(), "/ws?topics=pose");
  ws_reader as_binary(d.port(), "/ws?topics=pose,gesture&encoding=binary");

  // Both start with the skeleton, as JSON text.
  std::vector<std::string> bone_names;
  for (ws_reader* c : {&as_json, &as_binary}) {
    const auto first = c->read(5000ms);
    ASSERT_TRUE(first);
    EXPECT_FALSE(first->binary);
    const json skeleton = json::parse(first->bytes);
    ASSERT_EQ(skeleton["type"], "skeleton");
    bone_names.clear();
    for (const auto& b : skeleton["bones"]) bone_names.push_back(b["name"]);
  }
  ASSERT_EQ(bone_names.size(), 19u);

  std::map<uint64_t, json> json_poses;
  std::map<uint64_t, mpos_frame> binary_poses;
  const auto deadline = std::chrono::steady_clock::now() + 15s;
  while (std::chrono::steady_clock::now() < deadline &&
         (json_poses.size() < 60 || binary_poses.size() < 60)) {
    if (json_poses.size() < 60) {
      const auto m = as_json.read(3000ms);
      ASSERT_TRUE(m);
      ASSERT_FALSE(m->binary);
      const json j = json::parse(m->bytes);
      if (j["type"] == "pose") json_poses[j["seq"].get<uint64_t>()] = j;
    }
    if (binary_poses.size() < 60) {
      const auto m = as_binary.read(3000ms);
      ASSERT_TRUE(m);
      if (!m->binary) {  // gestures (and nothing else) stay JSON text
        EXPECT_EQ(json::parse(m->bytes)["type"], "gesture");
        continue;
      }
      const auto f = read_mpos(m->bytes);
      ASSERT_TRUE(f) << "not an MPOS frame of " << m->bytes.size() << " bytes";
      EXPECT_EQ(m->bytes.size(), 340u);
      binary_poses[f->seq] = *f;
    }
  }
  // Latest-pose-wins may skip a frame for one client; most seqs reach both.
  int compared = 0;
  for (const auto& [seq, f] : binary_poses) {
    const auto it = json_poses.find(seq);
    if (it == json_poses.end()) continue;
    ++compared;
    const json& j = it->second;
    EXPECT_EQ(f.t, j["t"].get<double>()) << "seq " << seq;  // f64 and the JSON's exact time
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.root[k], j["root"][k].get<double>(), 1e-5);
    ASSERT_EQ(f.q.size(), bone_names.size());
    for (size_t b = 0; b < bone_names.size(); ++b)
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(f.q[b][k], j["q"][bone_names[b]][k].get<double>(), 1e-5)
            << bone_names[b] << " seq " << seq;
  }
  EXPECT_GE(compared, 20);
}

// The value of one sample of the Prometheus text, e.g. marionette_ws_messages_encoded_total.
double metric(uint16_t port, const std::string& name) {
  std::istringstream lines(http_get(port, "/metrics").body);
  std::string line;
  while (std::getline(lines, line))
    if (line.rfind(name, 0) == 0 && line.size() > name.size() &&
        (line[name.size()] == ' ' || line[name.size()] == '{'))
      return std::stod(line.substr(line.rfind(' ') + 1));
  return -1;
}

TEST(Outputs, APoseIsEncodedOncePerEncodingWhateverTheNumberOfClients) {
  daemon_process d(real_config(demo_pipeline(replay_realtime())));
  std::vector<std::unique_ptr<ws_reader>> clients;
  for (int i = 0; i < 3; ++i)
    clients.push_back(std::make_unique<ws_reader>(d.port(), "/ws?topics=pose&encoding=binary"));
  for (int i = 0; i < 2; ++i) clients.push_back(std::make_unique<ws_reader>(d.port(), "/ws?topics=pose"));
  // Every client has joined once it got its skeleton and a pose.
  for (auto& c : clients)
    for (int k = 0; k < 2; ++k) ASSERT_TRUE(c->read(5000ms));
  const auto poses_made = [&] {
    return stage_of(http_get(d.port(), "/api/pipeline").json(), "synthesizer")["counters"]["emitted"]
        .get<double>();
  };
  const double encoded0 = metric(d.port(), "marionette_ws_messages_encoded_total"), poses0 = poses_made();
  ASSERT_GE(encoded0, 0) << "no marionette_ws_messages_encoded_total in /metrics";
  // Keep the clients reading so none of them is stalled, for about a second of poses.
  const auto until = std::chrono::steady_clock::now() + 1200ms;
  while (std::chrono::steady_clock::now() < until)
    for (auto& c : clients) ASSERT_TRUE(c->read(3000ms));
  const double encoded1 = metric(d.port(), "marionette_ws_messages_encoded_total"), poses1 = poses_made();
  ASSERT_GT(poses1 - poses0, 30);
  // Two encodings in use: two encodings per pose (five if each client had its own), give or take
  // the poses made between the two reads.
  const double per_pose = (encoded1 - encoded0) / (poses1 - poses0);
  EXPECT_GT(per_pose, 1.8);
  EXPECT_LT(per_pose, 2.2);
}

TEST(Outputs, AnUnknownEncodingIsRefused) {
  daemon_process d(real_config(demo_pipeline(replay_realtime())));
  const auto r = http_request(d.port(), "GET", "/ws?encoding=msgpack", "",
                              {{"Connection", "Upgrade"},
                               {"Upgrade", "websocket"},
                               {"Sec-WebSocket-Version", "13"},
                               {"Sec-WebSocket-Key", "dGhlIHNhbXBsZSBub25jZQ=="}});
  EXPECT_EQ(r.status, 400u);
  EXPECT_EQ(r.json()["error"], "invalid encoding");
  EXPECT_EQ(r.json()["detail"], "unknown encoding \"msgpack\" (known: json, binary)");
}

TEST(Outputs, RecordsPosesOverRestAndExportsBvhTheSynthesizerLoads) {
  daemon_process d(real_config(
      demo_pipeline(replay_realtime(), json::array({{{"id", "recorder"}, {"stage", "sink.recorder"}}}))));
  const auto post = [&](const std::string& target, const json& body) {
    return http_request(d.port(), "POST", target, body.is_null() ? "" : body.dump(),
                        {{"Content-Type", "application/json"}});
  };
  EXPECT_EQ(post("/api/recordings/poses/stop", nullptr).status, 409u);
  EXPECT_EQ(post("/api/recordings/poses", {{"name", "../x"}}).status, 422u);
  ASSERT_EQ(post("/api/recordings/poses", {{"name", "take-1"}}).status, 201u);
  EXPECT_EQ(post("/api/recordings/poses", {{"name", "take-2"}}).status, 409u);
  ASSERT_TRUE(eventually([&] {
    const json list = http_get(d.port(), "/api/recordings/poses").json();
    return list["recording"].is_object() && list["recording"]["frames"].get<int>() >= 60;
  }));
  const auto stopped = post("/api/recordings/poses/stop", nullptr);
  ASSERT_EQ(stopped.status, 200u) << stopped.body;
  const json summary = stopped.json();
  EXPECT_EQ(summary["name"], "take-1");
  const size_t frames = summary["frames"];
  EXPECT_GE(frames, 60u);
  EXPECT_EQ(summary["bones"], 19);

  const json list = http_get(d.port(), "/api/recordings/poses").json();
  ASSERT_EQ(list["recordings"].size(), 1u);
  EXPECT_EQ(list["recordings"][0]["name"], "take-1");
  EXPECT_TRUE(list["recording"].is_null());

  const auto raw = http_get(d.port(), "/api/recordings/poses/take-1.ndjson");
  ASSERT_EQ(raw.status, 200u);
  EXPECT_EQ(raw.headers.at("content-type"), "application/x-ndjson");
  std::istringstream lines(raw.body);
  std::string line;
  size_t poses = 0;
  double last_t = -1;
  std::getline(lines, line);
  EXPECT_EQ(json::parse(line)["type"], "skeleton");
  while (std::getline(lines, line)) {
    const json p = json::parse(line);
    ASSERT_EQ(p["type"], "pose");
    EXPECT_GE(p["t"].get<double>(), last_t);
    last_t = p["t"];
    ++poses;
  }
  EXPECT_EQ(poses, frames);

  const auto bvh = http_get(d.port(), "/api/recordings/poses/take-1.bvh");
  ASSERT_EQ(bvh.status, 200u);
  EXPECT_EQ(bvh.body.rfind("HIERARCHY", 0), 0u);
  EXPECT_EQ(http_get(d.port(), "/api/recordings/poses/take-9.bvh").status, 404u);
  EXPECT_EQ(http_get(d.port(), "/api/recordings/poses/take-1.fbx").status, 404u);

  // The synthesizer's own BVH loader and retargeting take the export as a clip.
  const auto clip =
      http_request(d.port(), "POST", "/api/clips?name=recorded", bvh.body, {{"Content-Type", "text/plain"}});
  ASSERT_EQ(clip.status, 201u) << clip.body;
  EXPECT_GE(clip.json()["frames"].get<int>(), 2);
}

TEST(Outputs, ASensorRecordingReplayedTwiceRecordsTheSamePoses) {
  // Two pipelines in one daemon replay the same file as fast as they can, each recording its
  // poses from the start; at shutdown both recordings are saved.
  const fs::path dir = fs::temp_directory_path() / ("marionette-outputs-it-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const json replay = {
      {"file", source_dir + "/data/demo/digits-replay.csv"}, {"loop", false}, {"rate", "max"}};
  json pipelines = json::array();
  for (const char* name : {"first", "second"})
    pipelines.push_back(
        {{"name", name},
         {"stages",
          demo_pipeline(
              replay, json::array({{{"id", "recorder"},
                                    {"stage", "sink.recorder"},
                                    {"params", {{"dir", (dir / name).string()}, {"record", "replay"}}}}}))}});
  daemon_process d(real_config(pipelines, true));
  for (const char* name : {"first", "second"}) {
    // Done: the replay finished (it was connected, emitted, and disconnected), nothing is
    // queued, and the recorder got every message the stages before it made (it takes them all,
    // and keeps the poses).
    ASSERT_TRUE(eventually(
        [&] {
          const json p = http_get(d.port(), std::string("/api/pipeline?name=") + name).json();
          const json sensor = stage_of(p, "sensor"), recorder = stage_of(p, "recorder");
          uint64_t made = 0;
          for (const char* id : {"sensor", "fusion", "recognizer", "synthesizer"})
            made += stage_of(p, id)["counters"]["emitted"].get<uint64_t>();
          return sensor["counters"]["emitted"].get<uint64_t>() > 2000 &&
                 sensor["gauges"].value("connected", 1.0) == 0.0 &&
                 p["queue"]["pending"].get<uint64_t>() == 0 && recorder["counters"]["received"] == made;
        },
        30s))
        << name;
  }
  ASSERT_EQ(d.stop(SIGTERM, 10s), 0);
  std::string recorded[2];
  int i = 0;
  for (const char* name : {"first", "second"}) {
    std::ifstream in(dir / name / "replay.ndjson");
    std::stringstream text;
    text << in.rdbuf();
    recorded[i++] = text.str();
  }
  const auto count_lines = [](const std::string& s) { return std::count(s.begin(), s.end(), '\n'); };
  EXPECT_GT(count_lines(recorded[0]), 2000);
  EXPECT_EQ(count_lines(recorded[0]), count_lines(recorded[1]));
  EXPECT_TRUE(recorded[0] == recorded[1]) << "the two replays recorded different poses";
  fs::remove_all(dir);
}

// The OpenAPI file's paths and their methods, read with a minimal YAML reading: a path is a
// two-space-indented key starting with '/' under `paths:`, a method a four-space-indented key.
std::map<std::string, std::set<std::string>> openapi_operations(const std::string& text) {
  std::map<std::string, std::set<std::string>> out;
  std::istringstream in(text);
  std::string line, path;
  bool in_paths = false;
  const std::regex path_key(R"(^  (/[^:\s]*):\s*$)"),
      method_key(R"(^    (get|put|post|delete|patch|head|options):\s*$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ' && line[0] != '#') in_paths = line.rfind("paths:", 0) == 0;
    if (!in_paths) continue;
    if (std::regex_match(line, m, path_key)) {
      path = m[1];
      out[path];
    } else if (!path.empty() && std::regex_match(line, m, method_key)) {
      std::string method = m[1];
      for (auto& c : method) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      out[path].insert(method);
    }
  }
  return out;
}

// A daemon with every stage that serves routes: the demo chain with a recorder, and a pipeline
// that replays a one-frame pose recording written for it.
struct all_routes_daemon {
  fs::path dir = fs::temp_directory_path() / ("marionette-outputs-routes-" + std::to_string(::getpid()));
  std::optional<daemon_process> d;
  all_routes_daemon() {
    fs::create_directories(dir);
    std::ofstream(dir / "one.ndjson")
        << R"({"type":"skeleton","bones":[{"name":"hips","parent":-1,"rest":[0,1,0]}]})"
           "\n"
        << R"({"type":"pose","seq":1,"t":0.5,"root":[0,1,0],"q":{"hips":[0,0,0,1]}})"
           "\n";
    json pipelines = json::array(
        {{{"name", "default"},
          {"stages", demo_pipeline(replay_realtime(),
                                   json::array({{{"id", "recorder"}, {"stage", "sink.recorder"}}}))}},
         {{"name", "replay"},
          {"stages",
           json::array({{{"id", "replay"},
                         {"stage", "sensor.pose_replay"},
                         {"params", {{"file", (dir / "one.ndjson").string()}, {"autostart", false}}}}})}}});
    d.emplace(real_config(pipelines, true));
  }
  ~all_routes_daemon() {
    d.reset();
    fs::remove_all(dir);
  }
  uint16_t port() const { return d->port(); }
};

// api/openapi.yaml as JSON, read by Debian's python3-yaml (installed by scripts/bootstrap).
json yaml_to_json(const std::string& yaml_file) {
  const std::string command =
      "python3 -c 'import json, sys, yaml; json.dump(yaml.safe_load(open(sys.argv[1])), sys.stdout)' '" +
      yaml_file + "'";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return json();
  std::string out;
  char buffer[65536];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  if (::pclose(pipe) != 0) return json();
  return json::parse(out, nullptr, false);
}

// An OpenAPI 3.0 schema in the JSON Schema subset of config/json_schema.hpp: $ref resolved,
// allOf merged, nullable as a "null" type, annotations dropped. A keyword that constrains values
// and that the subset lacks is an error, so no constraint of the document goes unchecked.
json to_subset_schema(const json& schema, const json& doc, const std::string& at, int depth = 0) {
  if (depth > 32) throw std::runtime_error(at + ": $ref nesting too deep");
  if (!schema.is_object()) throw std::runtime_error(at + ": a schema must be an object");
  if (schema.contains("$ref")) {
    const std::string ref = schema["$ref"];
    const std::string prefix = "#/components/schemas/";
    if (ref.rfind(prefix, 0) != 0 || !doc["components"]["schemas"].contains(ref.substr(prefix.size())))
      throw std::runtime_error(at + ": unresolved $ref " + ref);
    return to_subset_schema(doc["components"]["schemas"][ref.substr(prefix.size())], doc, ref, depth + 1);
  }
  static const std::set<std::string> annotations{"description", "title",     "example",    "format",
                                                 "readOnly",    "writeOnly", "deprecated", "externalDocs"};
  static const std::set<std::string> same{"type",     "enum",      "default",   "minimum",
                                          "maximum",  "minLength", "maxLength", "pattern",
                                          "minItems", "maxItems",  "required"};
  json out = json::object();
  for (const auto& [key, value] : schema.items()) {
    if (annotations.count(key) || key == "nullable") continue;
    if (same.count(key)) {
      out[key] = value;
    } else if (key == "exclusiveMinimum" || key == "exclusiveMaximum") {
      // OpenAPI 3.0: a boolean on minimum/maximum; the subset takes the bound itself.
      const std::string bound = key == "exclusiveMinimum" ? "minimum" : "maximum";
      if (value == true) out[key] = schema.at(bound);
    } else if (key == "properties") {
      out[key] = json::object();
      for (const auto& [name, sub] : value.items())
        out[key][name] = to_subset_schema(sub, doc, at + ".properties." + name, depth);
    } else if (key == "items") {
      out[key] = to_subset_schema(value, doc, at + ".items", depth);
    } else if (key == "additionalProperties") {
      out[key] =
          value.is_boolean() ? value : to_subset_schema(value, doc, at + ".additionalProperties", depth);
    } else if (key == "oneOf") {
      out[key] = json::array();
      for (size_t i = 0; i < value.size(); ++i)
        out[key].push_back(to_subset_schema(value[i], doc, at + ".oneOf", depth));
    } else if (key == "allOf") {
      for (const auto& part : value) {
        const json merged = to_subset_schema(part, doc, at + ".allOf", depth);  // kept: see above
        for (const auto& [k, v] : merged.items()) {
          if (out.contains(k) && out[k] != v) throw std::runtime_error(at + ": allOf parts disagree on " + k);
          out[k] = v;
        }
      }
    } else {
      throw std::runtime_error(at + ": keyword " + key + " is not checked by the subset validator");
    }
  }
  if (out.contains("exclusiveMinimum") || out.contains("exclusiveMaximum")) {
    if (out.contains("exclusiveMinimum")) out.erase("minimum");
    if (out.contains("exclusiveMaximum")) out.erase("maximum");
  }
  if (schema.value("nullable", false)) {
    if (out.contains("type")) out["type"] = json::array({out["type"], "null"});
    if (out.contains("enum")) out["enum"].push_back(nullptr);
  }
  return out;
}

// Every example of the document with the schema it illustrates: `example` and `examples.*.value`
// beside a `schema` (media types, parameters) and `example` inside a schema object.
struct documented_example {
  std::string where;
  json schema;  // OpenAPI form
  json value;
};

void collect_examples(const json& node, const std::string& at, bool is_schema,
                      std::vector<documented_example>& out) {
  if (node.is_array()) {
    for (size_t i = 0; i < node.size(); ++i)
      collect_examples(node[i], at + "/" + std::to_string(i), false, out);
    return;
  }
  if (!node.is_object()) return;
  if (is_schema) {
    if (node.contains("example")) out.push_back({at, node, node["example"]});
    if (node.contains("properties"))
      for (const auto& [name, sub] : node["properties"].items())
        collect_examples(sub, at + "/properties/" + name, true, out);
    for (const char* key : {"items", "additionalProperties"})
      if (node.contains(key)) collect_examples(node[key], at + "/" + key, true, out);
    for (const char* key : {"allOf", "oneOf"})
      if (node.contains(key))
        for (size_t i = 0; i < node[key].size(); ++i)
          collect_examples(node[key][i], at + "/" + key + "/" + std::to_string(i), true, out);
    return;
  }
  if (node.contains("schema")) {
    if (node.contains("example")) out.push_back({at + "/example", node["schema"], node["example"]});
    if (node.contains("examples"))
      for (const auto& [name, ex] : node["examples"].items())
        out.push_back({at + "/examples/" + name, node["schema"], ex.value("value", json())});
  }
  for (const auto& [key, sub] : node.items()) {
    const bool schema_here = key == "schema" || at == "/components/schemas";
    if (key == "example" || key == "examples") continue;
    collect_examples(sub, at + "/" + key, schema_here, out);
  }
}

// The document the daemon serves, as JSON (through a file: python3-yaml reads it as users' tools do).
json served_document(uint16_t port) {
  const auto served = http_get(port, "/api/openapi.yaml");
  if (served.status != 200) return json();
  const fs::path file =
      fs::temp_directory_path() / ("marionette-served-openapi-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << served.body;
  json doc = yaml_to_json(file.string());
  fs::remove(file);
  return doc;
}

TEST(Outputs, EveryRegisteredRouteIsInTheOpenApiDocument) {
  all_routes_daemon d;
  const auto r = http_get(d.port(), "/api/routes");
  ASSERT_EQ(r.status, 200u);
  std::ifstream in(source_dir + "/api/openapi.yaml");
  ASSERT_TRUE(in) << "api/openapi.yaml is missing";
  std::stringstream text;
  text << in.rdbuf();
  ASSERT_EQ(text.str().rfind("openapi: 3.0", 0), 0u);
  const auto in_file = openapi_operations(text.str());
  const json served_doc = served_document(d.port());
  ASSERT_TRUE(served_doc.is_object());
  std::map<std::string, std::set<std::string>> documented;
  for (const auto& [path, item] : served_doc["paths"].items())
    for (const auto& [method, op] : item.items()) {
      std::string m = method;
      for (auto& c : m) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      if (m != "PARAMETERS") documented[path].insert(m);
    }

  std::set<std::pair<std::string, std::string>> served;
  const json routes = r.json()["routes"];  // kept: a loop over a temporary's member would dangle
  ASSERT_GE(routes.size(), 24u);
  for (const auto& route : routes) {
    const std::string method = route["method"], pattern = route["pattern"];
    served.insert({method, pattern});
    const auto it = documented.find(pattern);
    EXPECT_TRUE(it != documented.end() && it->second.count(method))
        << method << " " << pattern << " is not in the served document";
    // The shipped stages' own patterns are the contract: api/openapi.yaml has each of them.
    if (pattern.rfind("/api/pipelines/", 0) != 0) {
      const auto f = in_file.find(pattern);
      EXPECT_TRUE(f != in_file.end() && f->second.count(method))
          << method << " " << pattern << " is not in api/openapi.yaml";
    }
  }
  // Every stage's routes are there (recognizer, synthesizer, recorder) and the daemon's own, and
  // each stage instance's under its prefix.
  for (const auto& [method, pattern] : std::vector<std::pair<std::string, std::string>>{
           {"GET", "/api/health"},
           {"GET", "/api/routes"},
           {"GET", "/metrics"},
           {"GET", "/api/templates"},
           {"GET", "/api/pipelines/default/stages/recognizer/templates"},
           {"PUT", "/api/mappings/{id}"},
           {"PUT", "/api/pipelines/default/stages/synthesizer/mappings/{id}"},
           {"POST", "/api/recordings/poses"},
           {"POST", "/api/replays/poses/start"},
           {"POST", "/api/pipelines/replay/stages/replay/replays/poses/start"},
           {"GET", "/api/openapi.yaml"},
           {"GET", "/api/skeleton"}})
    EXPECT_TRUE(served.count({method, pattern})) << method << " " << pattern << " is not served";
  // And the documents describe nothing the daemon does not serve (the stream is not a route).
  EXPECT_TRUE(documented.count("/ws"));
  for (const auto& [path, methods] : documented) {
    if (path == "/ws") continue;
    for (const auto& method : methods)
      EXPECT_TRUE(served.count({method, path})) << method << " " << path << " is documented but not served";
  }
  for (const auto& [path, methods] : in_file)
    EXPECT_TRUE(documented.count(path) && documented[path] == methods)
        << path << " is not served as api/openapi.yaml has it";
}

TEST(Outputs, TheOpenApiDocumentIsServedAndEachExampleValidates) {
  all_routes_daemon d;
  const auto served = http_get(d.port(), "/api/openapi.yaml");
  ASSERT_EQ(served.status, 200u);
  EXPECT_EQ(served.headers.at("content-type"), "application/yaml");

  const json doc = yaml_to_json(source_dir + "/api/openapi.yaml");
  ASSERT_TRUE(doc.is_object()) << "python3 -c 'import yaml' failed: run scripts/bootstrap";
  // The served document is api/openapi.yaml, value for value (a quoted "200" stays a string), with
  // the stage instances' routes added.
  const json served_doc = served_document(d.port());
  ASSERT_TRUE(served_doc.is_object());
  for (const auto& [key, value] : doc.items())
    if (key != "paths" && key != "tags") EXPECT_EQ(served_doc[key], value) << key;
  for (const auto& [path, item] : doc["paths"].items()) EXPECT_EQ(served_doc["paths"][path], item) << path;
  for (const auto& tag : doc["tags"])
    EXPECT_NE(std::find(served_doc["tags"].begin(), served_doc["tags"].end(), tag), served_doc["tags"].end());
  std::vector<documented_example> examples;
  collect_examples(doc, "", false, examples);
  ASSERT_GE(examples.size(), 15u);
  for (const auto& ex : examples) {
    json subset;
    try {
      subset = to_subset_schema(ex.schema, doc, ex.where);
    } catch (const std::exception& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    const auto bad_schema = marionette::config::check_schema(subset);
    EXPECT_FALSE(bad_schema) << ex.where << ": " << bad_schema->path << ": " << bad_schema->message;
    json value = ex.value;
    const auto invalid = marionette::config::validate(subset, value);
    EXPECT_FALSE(invalid) << ex.where << ": " << invalid->path << ": " << invalid->message;
  }
  // The check can fail: the health example with a status the schema does not allow.
  const json& health = doc["paths"]["/api/health"]["get"]["responses"]["200"]["content"]["application/json"];
  json wrong = health["example"];
  wrong["status"] = "fine";
  const auto refused = marionette::config::validate(to_subset_schema(health["schema"], doc, "health"), wrong);
  ASSERT_TRUE(refused.has_value());
  EXPECT_EQ(refused->path, "status");
}

// What Prometheus needs of /metrics: every series a stage knows from the start (a rate() needs
// the series before its first increment), no empty label, and the two latency histograms.
TEST(Outputs, MetricsHaveEveryKnownSeriesFromTheStartAndTheLatencyHistograms) {
  daemon_process d(real_config(demo_pipeline(replay_realtime())));
  const std::string before = http_get(d.port(), "/metrics").body;
  const std::string sensor = "stage=\"sensor\"", fusion = "stage=\"fusion\"";
  using marionette::testing::metric_value;
  // Counted by nothing yet, present at 0.
  for (const char* reason : {"malformed", "bad_crc", "time_backwards"})
    EXPECT_EQ(metric_value(before, "marionette_stage_events_total",
                           {sensor, "name=\"dropped\"", std::string("reason=\"") + reason + "\""}),
              0.0)
        << reason;
  EXPECT_EQ(metric_value(before, "marionette_stage_events_total", {fusion, "name=\"time_restarts\""}), 0.0);
  EXPECT_EQ(before.find("reason=\"\""), std::string::npos) << "an empty reason label";
  EXPECT_EQ(before.find("marionette_stage_gauge"), std::string::npos);
  EXPECT_NE(before.find("# TYPE marionette_http_request_duration_seconds histogram"), std::string::npos);
  EXPECT_NE(before.find("# TYPE marionette_pipeline_sample_to_pose_seconds histogram"), std::string::npos);

  // After some poses and requests the histograms have counted them, within their buckets.
  ASSERT_TRUE(eventually([&] {
    return metric_value(http_get(d.port(), "/metrics").body,
                        "marionette_pipeline_sample_to_pose_seconds_count", {"pipeline=\"default\""})
               .value_or(0) >= 20;
  }));
  for (int i = 0; i < 5; ++i) http_get(d.port(), "/api/health");
  const std::string after = http_get(d.port(), "/metrics").body;
  const double poses = *metric_value(after, "marionette_pipeline_sample_to_pose_seconds_count", {});
  EXPECT_EQ(metric_value(after, "marionette_pipeline_sample_to_pose_seconds_bucket", {"le=\"+Inf\""}), poses);
  // A pose leaves the daemon within a quarter of a second of its sample, however busy the machine.
  EXPECT_EQ(metric_value(after, "marionette_pipeline_sample_to_pose_seconds_bucket", {"le=\"0.25\""}), poses);
  EXPECT_GE(metric_value(after, "marionette_http_request_duration_seconds_count", {}).value_or(0), 5.0);
  EXPECT_GT(metric_value(after, "marionette_http_request_duration_seconds_sum", {}).value_or(0), 0.0);
}

// sink.mqtt without its broker: /api/health says degraded, which stage and why, and the log has
// one line per change however many attempts fail; the broker coming and going is seen both ways.
TEST(Outputs, AnMqttSinkWithoutItsBrokerMakesHealthDegradedAndSaysWhyOnce) {
  const uint16_t broker_port = marionette::testing::free_port();
  const std::string broker_address = "127.0.0.1:" + std::to_string(broker_port);
  daemon_process d(real_config(demo_pipeline(
      replay_realtime(),
      json::array(
          {{{"id", "mqtt"},
            {"stage", "sink.mqtt"},
            {"params", {{"broker", broker_address}, {"reconnect_min_s", 1}, {"reconnect_max_s", 1}}}}}))));
  const auto health = [&] { return http_get(d.port(), "/api/health").json(); };
  const auto count = [&](const std::string& what) {
    const std::string log = d.stderr_text();
    size_t n = 0;
    for (size_t at = log.find(what); at != std::string::npos; at = log.find(what, at + 1)) ++n;
    return n;
  };
  ASSERT_TRUE(eventually([&] { return health()["status"] == "degraded"; }, 10s));
  json h = health();
  ASSERT_EQ(h["degraded"].size(), 1u) << h.dump();
  EXPECT_EQ(h["degraded"][0]["pipeline"], "default");
  EXPECT_EQ(h["degraded"][0]["stage"], "mqtt");
  EXPECT_EQ(
      h["degraded"][0]["reason"].get<std::string>().rfind("broker " + broker_address + " unreachable: ", 0),
      0u)
      << h.dump();
  EXPECT_EQ(marionette::testing::pipeline_stage(d.port(), "mqtt")["health"]["state"], "degraded");
  // Three more attempts fail (one a second): still one line.
  std::this_thread::sleep_for(3500ms);
  EXPECT_EQ(count("[default/mqtt] degraded: "), 1u) << d.stderr_text();

  marionette::testing::broker broker(broker_port);
  ASSERT_TRUE(eventually([&] { return health()["status"] == "ok"; }, 10s)) << health().dump();
  EXPECT_TRUE(health()["degraded"].empty());
  EXPECT_EQ(count("[default/mqtt] working again"), 1u) << d.stderr_text();

  broker.stop();
  ASSERT_TRUE(eventually([&] { return health()["status"] == "degraded"; }, 20s));
  EXPECT_EQ(health()["degraded"][0]["reason"].get<std::string>().rfind("broker " + broker_address, 0), 0u);
  std::this_thread::sleep_for(2500ms);
  EXPECT_EQ(count("[default/mqtt] degraded: "), 2u) << d.stderr_text();
  broker.start();
  ASSERT_TRUE(eventually([&] { return health()["status"] == "ok"; }, 10s));
  EXPECT_EQ(count("[default/mqtt] working again"), 2u) << d.stderr_text();
}

// A curl user on the stream's address learns that it is a WebSocket.
TEST(Outputs, TheStreamAddressWithoutAnUpgradeAnswers426) {
  daemon_process d(real_config(demo_pipeline(replay_realtime())));
  const auto r = http_get(d.port(), "/ws");
  EXPECT_EQ(r.status, 426u);
  EXPECT_EQ(r.headers.at("upgrade"), "websocket");
  EXPECT_EQ(r.json()["error"], "WebSocket upgrade required");
}

// GET /api/skeleton is the stream's skeleton message, field for field; ?pipeline= picks one.
TEST(Outputs, TheSkeletonRouteServesTheStreamsSkeletonMessage) {
  daemon_process d(real_config(demo_pipeline(replay_realtime())));
  json rest = http_get(d.port(), "/api/skeleton").json();
  ws_reader ws(d.port(), "/ws");
  const auto first = ws.read(5s);
  ASSERT_TRUE(first.has_value());
  json stream = json::parse(first->bytes);
  ASSERT_EQ(stream["type"], "skeleton");
  stream.erase("topics");  // a connection's own
  EXPECT_EQ(rest, stream);
  EXPECT_EQ(http_get(d.port(), "/api/skeleton?pipeline=default").json(), rest);
  EXPECT_EQ(http_get(d.port(), "/api/skeleton?pipeline=nope").status, 404u);
  // The joint groups a mapping may name are the synthesizer's, with its mappings.
  EXPECT_EQ(http_get(d.port(), "/api/mappings").json()["groups"]["rightArm"][0], "rightUpperArm");
}

}  // namespace outputs_it
