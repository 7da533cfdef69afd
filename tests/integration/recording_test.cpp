// Recordings of the real daemon with the real stage modules: one recording holds the sensor
// samples, motion, gesture events and poses of a pipeline, each stream complete and in order;
// and a pose recording replayed by sensor.pose_replay reaches /ws clients as the same poses (same
// skeleton, seq, t, root and rotations), never sooner than the recorded timing over the rate.
#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "support/daemon_process.hpp"

#include <gtest/gtest.h>

namespace recording_it {

namespace fs = std::filesystem;
using marionette::testing::daemon_process;
using marionette::testing::http_get;
using marionette::testing::http_request;
using marionette::testing::ws_client;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string source_dir = MARIONETTE_SOURCE_DIR;

json recording_config(const json& stages) {
  return {{"server", {{"bind", "127.0.0.1"}, {"port", 0}}},
          {"plugin_dirs", {std::string(MARIONETTE_BINARY_DIR) + "/plugins"}},
          {"pipeline", stages}};
}

// The demo's chain on the real modules, the bundled recording replayed once as fast as it goes,
// and a recorder that records `topics` from the start into dir/<name>.ndjson (saved at shutdown).
json recorded_demo(const fs::path& dir, const std::string& name, const json& topics) {
  return json::array(
      {{{"id", "sensor"},
        {"stage", "sensor.replay"},
        {"params",
         {{"file", source_dir + "/data/demo/digits-replay.csv"}, {"loop", false}, {"rate", "max"}}}},
       {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
       {{"id", "recognizer"}, {"stage", "recognizer.dtw"}, {"params", json::object()}},
       {{"id", "synthesizer"},
        {"stage", "synthesizer.ica"},
        {"params", {{"clips_dir", source_dir + "/data/clips"}, {"idle_after", 10}, {"tick_interval", 1}}}},
       {{"id", "recorder"},
        {"stage", "sink.recorder"},
        {"params", {{"dir", dir.string()}, {"record", name}, {"topics", topics}, {"max_frames", 1000000}}}}});
}

template <class Fn>
bool eventually(Fn fn, std::chrono::milliseconds within = 30s) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    if (fn()) return true;
    std::this_thread::sleep_for(50ms);
  }
  return fn();
}

json stage_named(const json& pipeline, const std::string& id) {
  for (const auto& s : pipeline["stages"])
    if (s["id"] == id) return s;
  return json();
}

uint64_t emitted(const json& pipeline, const std::string& id) {
  return stage_named(pipeline, id)["counters"]["emitted"].get<uint64_t>();
}

// Runs the recorded demo to its end and stops the daemon; returns the last /api/pipeline.
json run_to_the_end(daemon_process& d) {
  json last;
  const bool done = eventually([&] {
    last = http_get(d.port(), "/api/pipeline").json();
    return emitted(last, "sensor") > 2000 &&
           stage_named(last, "sensor")["gauges"].value("connected", 1.0) == 0.0 &&
           last["queue"]["pending"].get<uint64_t>() == 0 &&
           stage_named(last, "recorder")["counters"]["received"].get<uint64_t>() ==
               emitted(last, "sensor") + emitted(last, "fusion") + emitted(last, "recognizer") +
                   emitted(last, "synthesizer");
  });
  EXPECT_TRUE(done) << last.dump();
  EXPECT_EQ(d.stop(SIGTERM, 10s), 0);
  return last;
}

std::vector<json> read_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(json::parse(line));
  return lines;
}

class Recording : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("marionette-recording-it-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(Recording, OneFileHoldsEverySampleMotionGestureAndPoseInOrder) {
  daemon_process d(recording_config(recorded_demo(dir_, "all", {"imu", "motion", "gesture", "pose"})));
  const json p = run_to_the_end(d);
  const std::vector<json> lines = read_lines(dir_ / "all.ndjson");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0]["type"], "skeleton");
  std::map<std::string, uint64_t> count;
  std::map<std::string, double> last_t;
  for (size_t i = 1; i < lines.size(); ++i) {
    const std::string type = lines[i]["type"];
    ++count[type];
    // Each stream in the order the pipeline made it (a gesture's t is its cause's).
    ASSERT_TRUE(lines[i]["t"].is_number()) << lines[i].dump();
    EXPECT_GE(lines[i]["t"].get<double>(), last_t.count(type) ? last_t[type] : -1.0) << "line " << i;
    last_t[type] = lines[i]["t"];
  }
  EXPECT_EQ(count.size(), 4u);
  EXPECT_EQ(count["imu"], emitted(p, "sensor"));
  EXPECT_EQ(count["motion"], emitted(p, "fusion"));
  EXPECT_EQ(count["gesture"], emitted(p, "recognizer"));
  EXPECT_EQ(count["pose"], emitted(p, "synthesizer"));
  EXPECT_GE(count["gesture"], 2u) << "the demo recording holds gestures";
  // The samples are the file's: the first line of data/demo/digits-replay.csv.
  json first_imu;
  for (const auto& l : lines)
    if (l["type"] == "imu") {
      first_imu = l;
      break;
    }
  EXPECT_EQ(first_imu["t"], 0.0);
  EXPECT_NEAR(first_imu["accel"][1].get<double>(), 9.53170, 1e-9);
  EXPECT_NEAR(first_imu["gyro"][2].get<double>(), 0.311171, 1e-9);
  EXPECT_EQ(count["imu"], 2394u);
}

// The recording of a live pipeline, replayed in another daemon to a /ws client at 10x.
TEST_F(Recording, APoseRecordingReplayedGivesTheSamePoses) {
  {
    daemon_process recorder(recording_config(recorded_demo(dir_, "take", {"pose"})));
    run_to_the_end(recorder);
  }
  const fs::path file = dir_ / "take.ndjson";
  const std::vector<json> recorded = read_lines(file);
  ASSERT_GT(recorded.size(), 2000u);
  std::map<uint64_t, json> by_seq;
  for (size_t i = 1; i < recorded.size(); ++i) by_seq[recorded[i]["seq"].get<uint64_t>()] = recorded[i];
  ASSERT_EQ(by_seq.size(), recorded.size() - 1) << "seq numbers are unique";

  const double rate = 10.0;
  daemon_process d(recording_config(
      json::array({{{"id", "replay"},
                    {"stage", "sensor.pose_replay"},
                    {"params", {{"file", file.string()}, {"rate", rate}, {"autostart", false}}}}})));
  const auto post = [&](const std::string& target, const json& body) {
    return http_request(d.port(), "POST", target, body.dump(), {{"Content-Type", "application/json"}});
  };
  const json idle = http_get(d.port(), "/api/replays/poses").json();
  EXPECT_EQ(idle["frames"], recorded.size() - 1);
  EXPECT_EQ(idle["playing"], false);
  EXPECT_EQ(post("/api/replays/poses/start", {{"rate", 0}}).status, 422u);

  ws_client ws(d.port(), "/ws");
  const auto skeleton = ws.read_json(10s);
  ASSERT_TRUE(skeleton.has_value());
  ASSERT_EQ((*skeleton)["type"], "skeleton");
  ASSERT_EQ((*skeleton)["bones"].size(), recorded[0]["bones"].size());
  for (size_t i = 0; i < recorded[0]["bones"].size(); ++i) {
    EXPECT_EQ((*skeleton)["bones"][i]["name"], recorded[0]["bones"][i]["name"]);
    EXPECT_EQ((*skeleton)["bones"][i]["parent"], recorded[0]["bones"][i]["parent"]);
  }

  // The replay's clock starts after the request arrives: no frame may reach the client before
  // sent + (its t - the first t) / rate.
  const auto sent = std::chrono::steady_clock::now();
  const auto started = post("/api/replays/poses/start", json::object());
  ASSERT_EQ(started.status, 202u) << started.body;
  const uint64_t last_seq = by_seq.rbegin()->first;
  struct arrival {
    json pose;
    std::chrono::steady_clock::time_point at;
  };
  std::vector<arrival> got;
  const auto deadline = std::chrono::steady_clock::now() + 40s;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = ws.read_json(5s);
    ASSERT_TRUE(m.has_value()) << "the stream stopped after " << got.size() << " poses";
    if ((*m)["type"] != "pose") continue;
    got.push_back({*m, std::chrono::steady_clock::now()});
    if ((*m)["seq"].get<uint64_t>() == last_seq) break;
  }
  ASSERT_FALSE(got.empty());
  ASSERT_EQ(got.back().pose["seq"], last_seq) << "the replay did not reach its last frame";

  const double first_t = by_seq.begin()->second["t"];
  uint64_t previous = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    const json& g = got[i].pose;
    const uint64_t seq = g["seq"];
    ASSERT_TRUE(by_seq.count(seq)) << "seq " << seq << " is not in the recording";
    if (i) {
      EXPECT_GT(seq, previous) << "seq " << seq << " came after seq " << previous;
    }
    previous = seq;
    const json& r = by_seq[seq];
    EXPECT_EQ(g["t"].get<double>(), r["t"].get<double>()) << "seq " << seq;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(g["root"][k].get<double>(), r["root"][k].get<double>(), 1e-5);
    ASSERT_EQ(g["q"].size(), r["q"].size());
    for (const auto& [bone, q] : r["q"].items())
      for (int k = 0; k < 4; ++k)
        EXPECT_NEAR(g["q"][bone][k].get<double>(), q[k].get<double>(), 5e-6) << "seq " << seq << " " << bone;
    // Never earlier than the recorded timing over the rate (later is the machine's load).
    const double waited = std::chrono::duration<double>(got[i].at - sent).count();
    EXPECT_GE(waited, (r["t"].get<double>() - first_t) / rate) << "seq " << seq;
  }
  // Every frame either reached the client or was replaced by a newer one, for it (a slow client
  // keeps only the latest pose) or before the fan-out took it: none is lost otherwise. A pose handed over
  // late is counted when it arrives, so the count may trail for a moment.
  json p;
  EXPECT_TRUE(eventually([&] {
    p = http_get(d.port(), "/api/pipeline").json();
    return http_get(d.port(), "/api/replays/poses").json()["playing"] == false &&
           got.size() + p["clients"]["poses_replaced"].get<uint64_t>() +
                   p["clients"]["poses_coalesced"].get<uint64_t>() ==
               recorded.size() - 1;
  })) << got.size()
      << " received, " << p["clients"].dump();
  EXPECT_EQ(stage_named(p, "replay")["counters"]["emitted"], recorded.size() - 1);
  EXPECT_GE(got.size(), (recorded.size() - 1) / 2);
}

}  // namespace recording_it
