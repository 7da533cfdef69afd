// The demo as a newcomer gets it: the stages of config/default.json, as they are written there,
// in the real daemon, replaying data/demo/story.csv in a loop (faster than real time; the chain
// runs on sensor time). Each pass must tell the story of data/demo/README.md in order: a gesture
// recognized, one recognized early, an unknown one rejected, then live puppetry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;

namespace demo_story_test {

const std::string source_dir = MARIONETTE_SOURCE_DIR;

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// config/default.json's pipeline, its relative paths made absolute, the replay `rate` times faster.
json default_pipeline(double rate) {
  const json config = read_json_file(source_dir + "/config/default.json");
  json pipeline = config["pipeline"];
  for (auto& stage : pipeline)
    for (const char* key : {"file", "initial_templates", "clips_dir", "initial_mappings"})
      if (stage["params"].contains(key))
        stage["params"][key] = source_dir + "/config/" + stage["params"][key].get<std::string>();
  pipeline[0]["params"]["rate"] = rate;
  return pipeline;
}

struct part {
  std::string recording;
  double start, end;
};

// Angle between two unit quaternions (x, y, z, w), degrees.
double angle_deg(const json& a, const json& b) {
  double dot = 0.0;
  for (int k = 0; k < 4; ++k) dot += a[k].get<double>() * b[k].get<double>();
  return 2.0 * std::acos(std::min(1.0, std::abs(dot))) * 180.0 / M_PI;
}

TEST(DemoStory, EveryPassTellsTheStoryInOrder) {
  const json pipeline = default_pipeline(4.0);
  ASSERT_EQ(pipeline[0]["params"]["file"], source_dir + "/config/../data/demo/story.csv");
  daemon_process d(plugin_config(pipeline));
  std::vector<part> parts;
  const json windows = read_json_file(source_dir + "/data/demo/windows.json");  // held: see the loop
  for (const auto& w : windows["story"]) parts.push_back({w["recording"], w["start"], w["end"]});
  ASSERT_EQ(parts.size(), 4u);
  const double pass = parts.back().end + 0.02;  // the replay's next pass follows the file's end

  // The second and third passes: the first may have begun before the client connected, and the
  // ones after a wrap start from the board, as a newcomer's loop does.
  ws_client ws(d.port(), "/ws?topics=gesture,pose");
  std::vector<json> gestures, poses;
  read_until(ws, 60s, [&](const json& m) {
    if (m["type"] == "gesture") gestures.push_back(m);
    if (m["type"] == "pose") poses.push_back(m);
    return m["type"] == "pose" && m["t"].get<double>() > 3 * pass + 0.5;
  });
  ASSERT_GT(poses.size(), 100u) << d.stderr_text();

  for (int n = 1; n <= 2; ++n) {
    const double offset = n * pass;
    const auto within = [&](const json& e, const part& p) {
      const double mid = (e["start_t"].get<double>() + e["end_t"].get<double>()) / 2 - offset;
      return mid >= p.start && mid <= p.end;
    };
    const auto verdicts_in = [&](const part& p) {
      std::vector<json> out;
      for (const auto& e : gestures)
        if ((e["event"] == "recognized" || e["event"] == "rejected") && within(e, p)) out.push_back(e);
      return out;
    };
    // A partial within its class's threshold before the verdict: the mapped motion started early.
    const auto early_partial = [&](const json& verdict) -> std::optional<json> {
      for (const auto& e : gestures)
        if (e["event"] == "partial" && e["start_t"] == verdict["start_t"] && e["name"] == verdict["name"] &&
            e["distance"].get<double>() <= e["threshold"].get<double>())
          return e;
      return std::nullopt;
    };
    SCOPED_TRACE("pass " + std::to_string(n));

    // 1. digit1/16: the pass's first verdict, recognized at its end, with the speed and amplitude
    // the punch takes from it.
    ASSERT_EQ(parts[0].recording, "digit1/16");
    const auto first = verdicts_in(parts[0]);
    ASSERT_EQ(first.size(), 1u) << json(first).dump();
    const auto recognized = first.begin();
    ASSERT_EQ((*recognized)["event"], "recognized") << recognized->dump();
    EXPECT_EQ((*recognized)["name"], "digit1");
    EXPECT_FALSE(early_partial(*recognized)) << "digit1 is recognized at its end, not early";
    EXPECT_GT((*recognized)["features"]["speed"].get<double>(), 1.2);
    EXPECT_LT((*recognized)["features"]["amplitude"].get<double>(), 0.8);

    // 2. digit4/10: recognized, a partial within its threshold over a second before its end.
    const auto second = verdicts_in(parts[1]);
    ASSERT_EQ(second.size(), 1u) << json(second).dump();
    EXPECT_EQ(second[0]["event"], "recognized");
    EXPECT_EQ(second[0]["name"], "digit4");
    const auto early = early_partial(second[0]);
    ASSERT_TRUE(early) << "digit4's kick starts early";
    EXPECT_LT((*early)["t"].get<double>(), second[0]["end_t"].get<double>() - 1.0);

    // 3. digit8/12: no template of its own; rejected, its nearest class over that class's threshold.
    const auto third = verdicts_in(parts[2]);
    ASSERT_EQ(third.size(), 1u) << json(third).dump();
    EXPECT_EQ(third[0]["event"], "rejected");
    ASSERT_FALSE(third[0]["candidates"].empty());
    EXPECT_GT(third[0]["candidates"][0]["distance"].get<double>(),
              third[0]["candidates"][0]["threshold"].get<double>());
    EXPECT_LT((*recognized)["t"].get<double>(), second[0]["t"].get<double>());
    EXPECT_LT(second[0]["t"].get<double>(), third[0]["t"].get<double>());

    // 4. The board: nothing recognized, and the left arm follows it (puppetry) after the reset.
    const part& board = parts[3];
    for (const auto& e : verdicts_in(board)) {
      EXPECT_EQ(e["event"], "rejected") << e.dump();
      EXPECT_TRUE(e["candidates"].empty()) << "motion longer than any template: " << e.dump();
    }
    std::vector<json> arm;
    for (const auto& p : poses) {
      const double t = p["t"].get<double>() - offset;
      if (t >= board.start + 3.0 && t <= board.end) arm.push_back(p["q"]["leftUpperArm"]);
    }
    ASSERT_GT(arm.size(), 20u);
    double widest = 0.0;
    for (const auto& q : arm) widest = std::max(widest, angle_deg(q, arm.front()));
    EXPECT_GT(widest, 60.0) << "the puppet's arm turns with the board";
  }
  // Two full pose resets per pass (the phone's and the board's rest), from the recording's button.
  const json synth = pipeline_stage(d.port(), "synthesizer");
  EXPECT_GE(stage_value(synth, "resets.full"), 6.0) << synth.dump();
}

}  // namespace demo_story_test
