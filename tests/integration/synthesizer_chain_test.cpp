// The whole chain of real modules in the real daemon: real air-drawn digits (data/demo) streamed
// into sensor.tcp, fused, recognized, and turned into poses by synthesizer.ica. A mapping made
// over REST makes the mapped joints play the mapped clip on /ws; the same gesture performed
// faster reads as a faster gesture (the speed feature) and plays the clip faster.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "support/chain_support.hpp"
#include "support/daemon_process.hpp"

using namespace marionette::testing;
using namespace std::chrono_literals;
using nlohmann::json;

namespace synthesizer_chain_test {

struct quat {
  double w = 1, x = 0, y = 0, z = 0;
};

quat operator*(const quat& a, const quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

quat axis_turn(int axis, double degrees) {
  const double h = degrees * M_PI / 360.0;
  quat q{std::cos(h), 0, 0, 0};
  (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = std::sin(h);
  return q;
}

double angle_deg(const quat& a, const quat& b) {
  const double dot = std::abs(a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z);
  return 2.0 * std::acos(std::min(1.0, dot)) * 180.0 / M_PI;
}

// The bones of the mapping's joint group (rightArm).
const std::vector<std::string> arm = {"rightUpperArm", "rightLowerArm", "rightHand"};

// A clip written on the avatar skeleton (GET /api/clips/{name}?format=bvh): local rotations of
// the arm's bones per frame, composed in channel order as BVH does.
struct clip_rotations {
  double frame_time = 0;
  std::vector<std::vector<quat>> frames;  // [frame][arm bone]
};

clip_rotations parse_arm_rotations(const std::string& bvh) {
  std::istringstream in(bvh);
  std::vector<std::pair<std::string, std::vector<std::string>>> joints;  // name, channels
  std::string token;
  while (in >> token && token != "MOTION") {
    if (token == "ROOT" || token == "JOINT") {
      joints.emplace_back();
      in >> joints.back().first;
    } else if (token == "CHANNELS") {
      int n = 0;
      in >> n;
      for (int i = 0; i < n; ++i) {
        in >> token;
        joints.back().second.push_back(token);
      }
    }
  }
  int frames = 0;
  in >> token >> frames >> token >> token;  // "Frames:" N "Frame" "Time:"
  clip_rotations clip;
  in >> clip.frame_time;
  for (int f = 0; f < frames; ++f) {
    std::vector<quat> row(arm.size());
    for (const auto& [name, channels] : joints) {
      quat q;
      for (const auto& c : channels) {
        double v = 0;
        in >> v;
        if (c.size() == 9 && c.substr(1) == "rotation") q = q * axis_turn(c[0] - 'X', v);
      }
      const auto it = std::find(arm.begin(), arm.end(), name);
      if (it != arm.end()) row[size_t(it - arm.begin())] = q;
    }
    clip.frames.push_back(row);
  }
  return clip;
}

struct arm_pose {
  double t;
  std::vector<quat> q;  // per arm bone
};

// What one run of the chain gave: the recognized digit 0 and the pose frames caused by samples.
struct chain_run {
  json recognized;
  std::vector<arm_pose> poses;  // in sensor time order
  clip_rotations clip;
  std::string log;
};

// The demo replay's second digit 0 (digit0/12, data/demo/README.md): the stream starts in the
// rest before it, and from where it is over, in the rest before the next digit 1, the hand is
// held still.
constexpr double rest_before_digit0 = 14.6, rest_after_digit0 = 19.7;

// Streams digit0/12 and then the hand held still, with the digit's own segment [from, to)
// performed `faster` times faster (1: as recorded).
chain_run run_chain(double faster, double from, double to) {
  daemon_process d(plugin_config(json::array({
      {{"id", "sensor"}, {"stage", "sensor.tcp"}, {"params", {{"listen", "127.0.0.1:0"}, {"format", "csv"}}}},
      {{"id", "fusion"}, {"stage", "fusion.complementary"}, {"params", json::object()}},
      {{"id", "recognizer"}, {"stage", "recognizer.dtw"}, {"params", json::object()}},
      {{"id", "synthesizer"},
       {"stage", "synthesizer.ica"},
       {"params", {{"clips_dir", std::string(MARIONETTE_SOURCE_DIR) + "/data/clips"}}}},
  })));
  chain_run run;
  const uint16_t sensor_port = logged_sensor_port(d);
  if (import_template_classes(d.port(), demo_templates()["classes"]) != 201u) return run;
  // alpha 1 keeps the clip's own component, so the arm must follow the clip itself; the speed
  // feature sets its playback rate.
  const json mapping = {{"id", "digit0-punch"},
                        {"gesture", "digit0"},
                        {"clip", "punch"},
                        {"joints", {"rightArm"}},
                        {"operation", "blend"},
                        {"alpha", 1.0},
                        {"modulations", {{"speed", true}, {"amplitude", true}}}};
  const auto posted = http_request(d.port(), "POST", "/api/mappings", mapping.dump());
  EXPECT_EQ(posted.status, 201u) << posted.body;
  run.clip = parse_arm_rotations(http_get(d.port(), "/api/clips/punch?format=bvh").body);

  ws_client ws(d.port(), "/ws?topics=pose,gesture");
  const auto skeleton = ws.read_json(10s);
  EXPECT_TRUE(skeleton && (*skeleton)["type"] == "skeleton");

  // The clip (7.5 s) has played out and the arm is back at rest well before the end.
  csv_recording rec =
      held_still_after(read_csv_recording(demo_replay_path()), rest_after_digit0, rest_after_digit0 + 8.1);
  if (faster != 1.0) rec = faster_recording(rec, faster, from, to);
  // Pose frames caused by a sample carry its time; those of the idle timer (a quiet sensor,
  // before the stream and on a stall) carry wall-clock time and are left out.
  const std::set<double> sample_times(rec.t.begin(), rec.t.end());
  const auto caused_by_a_sample = [&](double t) {
    const auto it = sample_times.lower_bound(t - 1e-6);
    return it != sample_times.end() && *it <= t + 1e-6;
  };
  csv_sensor_feed feed(sensor_port, rec.header);
  std::thread sender([&] { feed.send(rec, rest_before_digit0, 1e9); });
  read_until(ws, 40s, [&](const json& m) {
    if (m["type"] == "gesture" && m["event"] == "recognized" && run.recognized.is_null()) run.recognized = m;
    if (m["type"] != "pose" || !caused_by_a_sample(m["t"].get<double>())) return false;
    arm_pose p{m["t"].get<double>(), {}};
    for (const auto& bone : arm) {
      const auto& v = m["q"][bone];
      p.q.push_back({v[3].get<double>(), v[0].get<double>(), v[1].get<double>(), v[2].get<double>()});
    }
    run.poses.push_back(p);
    return p.t >= rec.t.back() - 1e-6;
  });
  sender.join();
  run.log = d.stderr_text();
  return run;
}

// How one run followed the clip: each pose against its nearest clip frame.
struct clip_following {
  size_t first = 0, last = 0;         // the first and last pose on the clip (the episode)
  size_t episode = 0, on_clip = 0;    // poses in the episode, and those within 3 degrees of a frame
  size_t forward = 0, steps = 0;      // consecutive matches not going back in the clip
  double earliest = 1e9, latest = 0;  // clip time of the first and last frames matched, s
  double rate_after = 0;              // clip s per sensor s after the recognition (fitted)
  double range_deg = 0;               // how far the lower arm turned from its rest pose
  double seconds = 0;                 // sensor time from the first to the last pose on the clip
};

clip_following follow(const chain_run& run) {
  clip_following out;
  const double t_rec = run.recognized["t"].get<double>();
  const double clip_end = double(run.clip.frames.size() - 1) * run.clip.frame_time;
  std::vector<double> matched(run.poses.size(), -1.0);  // clip time, -1 when off the clip
  for (size_t i = 0; i < run.poses.size(); ++i) {
    double best = 1e9;
    size_t best_frame = 0;
    for (size_t f = 0; f < run.clip.frames.size(); ++f) {
      double worst_bone = 0;
      for (size_t b = 0; b < arm.size(); ++b)
        worst_bone = std::max(worst_bone, angle_deg(run.poses[i].q[b], run.clip.frames[f][b]));
      if (worst_bone < best) {
        best = worst_bone;
        best_frame = f;
      }
    }
    if (best < 3.0) matched[i] = double(best_frame) * run.clip.frame_time;
  }
  bool any = false;
  for (size_t i = 0; i < matched.size(); ++i)
    if (matched[i] >= 0) {
      if (!any) out.first = i;
      out.last = i;
      any = true;
    }
  if (!any) return out;
  out.episode = out.last - out.first + 1;
  out.seconds = run.poses[out.last].t - run.poses[out.first].t;
  double previous = -1;
  std::vector<std::pair<double, double>> fit;  // sensor time, clip time
  for (size_t i = out.first; i <= out.last; ++i) {
    out.range_deg = std::max(out.range_deg, angle_deg(run.poses.front().q[1], run.poses[i].q[1]));
    if (matched[i] < 0) continue;
    ++out.on_clip;
    out.earliest = std::min(out.earliest, matched[i]);
    out.latest = std::max(out.latest, matched[i]);
    if (previous >= 0) {
      ++out.steps;
      if (matched[i] >= previous - 0.1) ++out.forward;  // nearby frames look alike
    }
    previous = matched[i];
    // After the recognition and before the last frame (where the clip time stops).
    if (run.poses[i].t > t_rec + 0.05 && matched[i] < clip_end - 0.2)
      fit.emplace_back(run.poses[i].t, matched[i]);
  }
  double st = 0, sc = 0, stt = 0, stc = 0;
  for (const auto& [t, c] : fit) {
    st += t;
    sc += c;
    stt += t * t;
    stc += t * c;
  }
  const double n = double(fit.size());
  if (n > 5) out.rate_after = (n * stc - st * sc) / (n * stt - st * st);
  return out;
}

// The arm follows the punch clip from its start to its end, forwards, and then returns to rest.
void expect_plays_the_clip(const chain_run& run, const clip_following& c) {
  const double clip_end = double(run.clip.frames.size() - 1) * run.clip.frame_time;
  ASSERT_GT(c.episode, 50u) << run.log;
  EXPECT_GT(double(c.on_clip), 0.9 * double(c.episode)) << c.on_clip << " of " << c.episode;
  EXPECT_GT(double(c.forward), 0.95 * double(c.steps)) << c.forward << " of " << c.steps;
  EXPECT_LT(c.earliest, 0.5);
  EXPECT_GT(c.latest, clip_end - 0.3);
  // It starts early (a partial event leads with digit0) and ends after the recognition.
  EXPECT_LT(run.poses[c.first].t, run.recognized["t"].get<double>());
  EXPECT_GT(run.poses[c.last].t, run.recognized["t"].get<double>());
  // Before the gesture the arm rests, and after the clip it is back at rest.
  const arm_pose& at_start = run.poses.front();
  for (const auto& p : run.poses)
    if (p.t < run.recognized["start_t"].get<double>()) {
      EXPECT_LT(angle_deg(p.q[1], at_start.q[1]), 0.5) << "the arm moved before any gesture, t " << p.t;
    }
  EXPECT_LT(angle_deg(run.poses.back().q[1], at_start.q[1]), 0.5);
}

TEST(SynthesizerChain, AMappingMadeOverRestPlaysItsClipAndAFasterGestureMovesFaster) {
  const chain_run normal = run_chain(1.0, 0, 0);
  ASSERT_FALSE(normal.recognized.is_null()) << normal.log;
  ASSERT_EQ(normal.recognized["name"], "digit0");
  ASSERT_FALSE(normal.clip.frames.empty());
  const clip_following n = follow(normal);
  expect_plays_the_clip(normal, n);
  // After the recognition the clip plays at the gesture's speed (the template's duration over
  // the gesture's).
  const double speed_normal = normal.recognized["features"]["speed"].get<double>();
  EXPECT_NEAR(n.rate_after, std::clamp(speed_normal, 0.25, 4.0), 0.1 * speed_normal);

  // The same digit drawn 1.5 times faster (the segment the recognizer found, compressed).
  const double start = normal.recognized["start_t"].get<double>(),
               end = normal.recognized["end_t"].get<double>();
  const chain_run fast = run_chain(1.5, start, end);
  ASSERT_FALSE(fast.recognized.is_null()) << fast.log;
  ASSERT_EQ(fast.recognized["name"], "digit0");
  const double speed_fast = fast.recognized["features"]["speed"].get<double>();
  EXPECT_NEAR(speed_fast / speed_normal, 1.5, 0.1);
  EXPECT_NEAR(fast.recognized["features"]["duration"].get<double>() /
                  normal.recognized["features"]["duration"].get<double>(),
              1 / 1.5, 0.05);
  // Only the time was compressed, not the acceleration: the amplitude reads about the same.
  EXPECT_NEAR(fast.recognized["features"]["amplitude"].get<double>() /
                  normal.recognized["features"]["amplitude"].get<double>(),
              1.0, 0.2);
  const clip_following f = follow(fast);
  expect_plays_the_clip(fast, f);
  EXPECT_NEAR(f.rate_after / n.rate_after, speed_fast / speed_normal, 0.15);
  std::printf(
      "speed %.3f -> %.3f, playback rate %.3f -> %.3f, punch %.2f s -> %.2f s, lower arm range %.1f -> "
      "%.1f deg, on clip %zu/%zu and %zu/%zu\n",
      speed_normal, speed_fast, n.rate_after, f.rate_after, n.seconds, f.seconds, n.range_deg, f.range_deg,
      n.on_clip, n.episode, f.on_clip, f.episode);
  // The same punch (as far from rest) over sooner: the arm moves faster. (Pose frames a client
  // does not read in time are replaced by the latest, so a path length summed over the frames
  // received would depend on the machine's load; the clip's time and extent do not.)
  EXPECT_LT(f.seconds, n.seconds / 1.3) << f.seconds << " vs " << n.seconds;
  EXPECT_GT(n.range_deg, 30.0);
  EXPECT_NEAR(f.range_deg, n.range_deg, 5.0);
}

}  // namespace synthesizer_chain_test
