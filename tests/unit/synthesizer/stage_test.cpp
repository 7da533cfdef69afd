// The synthesizer.ica stage through the SDK with a small in-process host (static registration).
#include <gtest/gtest.h>

#include <marionette/sdk.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "avatar_skeleton.hpp"
#include "bvh.hpp"
#include "plugin_entry.hpp"
#include "rotation.hpp"

namespace marionette::synthesizer {
namespace {

namespace fs = std::filesystem;

// A host table that records emitted pose frames and answers REST calls.
struct test_host {
  mar_host table{};
  std::string data_dir;
  double clock = 0.0;
  std::vector<std::vector<std::array<double, 4>>> poses;
  std::vector<std::array<double, 3>> roots;
  std::vector<double> times;

  explicit test_host(std::string dir) : data_dir(std::move(dir)) {
    table.struct_size = sizeof(mar_host);
    table.host_data = this;
    table.log = [](const mar_host*, mar_log_level, const char*) {};
    table.emit = [](const mar_host* h, const mar_message* m) {
      auto* self = static_cast<test_host*>(h->host_data);
      if (m->type == MAR_MSG_POSE) {
        const mar_pose_frame& f = *m->as.pose;
        std::vector<std::array<double, 4>> q(f.bone_count);
        for (uint32_t i = 0; i < f.bone_count; ++i)
          q[i] = {f.rotations[i][0], f.rotations[i][1], f.rotations[i][2], f.rotations[i][3]};
        self->poses.push_back(q);
        self->roots.push_back({f.root[0], f.root[1], f.root[2]});
        self->times.push_back(f.t);
      }
      return MAR_OK;
    };
    table.now = [](const mar_host* h) { return static_cast<const test_host*>(h->host_data)->clock; };
    table.count = [](const mar_host*, const char*, const char*, uint64_t) {};
    table.gauge = [](const mar_host*, const char*, double) {};
    table.peer_extension = [](const mar_host*, const char*, mar_stage**) -> const void* { return nullptr; };
    table.data_dir = data_dir.c_str();
    table.stage_id = "synthesizer";
    table.pipeline_name = "test";
  }
};

struct rest_reply {
  int status = 0;
  std::string body;
};

class SynthesizerStage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(MARIONETTE_BINARY_DIR) / "tests" / "synthesizer_stage" /
           ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "clips");
    fs::create_directories(dir_ / "data");
    for (const char* take : {"kick_normal_001", "punch_normal_001"})
      fs::copy_file(
          std::string(MARIONETTE_SHARED_DIR) + "/data/bvh/bandai-namco-cc-by-nc/dataset-1_" + take + ".bvh",
          dir_ / "clips" / (std::string(take).substr(0, 5) + ".bvh"));
    host_ = std::make_unique<test_host>((dir_ / "data").string());
    create();
  }
  void TearDown() override {
    destroy();
    fs::remove_all(dir_);
  }
  void create() {
    const mar_plugin_entry* entry = marionette_synthesizer_plugin_entry();
    factory_ = static_cast<const mar_stage_factory*>(entry->get_factory(MARIONETTE_STAGE_FACTORY_ID));
    ASSERT_NE(factory_, nullptr);
    nlohmann::json params{{"clips_dir", (dir_ / "clips").string()},
                          {"tick_interval", 1.0 / 60},
                          {"idle_after", 0.1},
                          {"return_time", 0.3},
                          {"blend_in_time", 0.1},
                          {"history", 10.0},
                          {"idle_clip", ""}};
    params.update(extra_params_);
    mar_error error{};
    stage_ = factory_->create(factory_, 0, &host_->table, params.dump().c_str(), &error);
    create_error_ = error.message;
    if (expect_create_failure_) return;
    ASSERT_NE(stage_, nullptr) << error.message;
    rest_ = static_cast<const mar_rest_extension*>(stage_->get_extension(stage_, MARIONETTE_EXT_REST));
    ASSERT_NE(rest_, nullptr);
  }
  void destroy() {
    if (stage_) stage_->destroy(stage_);
    stage_ = nullptr;
  }

  rest_reply call(const std::string& method, const std::string& target, const std::string& body = "") {
    const std::string path = target.substr(0, target.find('?'));
    for (uint32_t i = 0; i < rest_->route_count; ++i) {
      const std::string pattern = rest_->routes[i].pattern;
      if (method != rest_->routes[i].method) continue;
      // match "/api/x/{name}" patterns
      std::vector<std::string> names, values;
      size_t p = 0, t = 0;
      bool ok = true;
      while (ok && p < pattern.size() && t <= path.size()) {
        if (pattern[p] == '{') {
          const size_t close = pattern.find('}', p);
          names.push_back(pattern.substr(p + 1, close - p - 1));
          const size_t end = path.find('/', t);
          values.push_back(path.substr(t, end == std::string::npos ? std::string::npos : end - t));
          t = end == std::string::npos ? path.size() : end;
          p = close + 1;
        } else {
          ok = t < path.size() && pattern[p] == path[t];
          ++p, ++t;
        }
      }
      if (!ok || p != pattern.size() || t != path.size()) continue;
      std::vector<const char*> n, v;
      for (auto& s : names) n.push_back(s.c_str());
      for (auto& s : values) v.push_back(s.c_str());
      mar_http_request request{method.c_str(),     target.c_str(),     body.data(), body.size(),
                               "application/json", uint32_t(n.size()), n.data(),    v.data()};
      rest_reply reply;
      mar_http_responder responder{&reply, [](void* c, int status, const char*, const char* b, size_t size) {
                                     auto* r = static_cast<rest_reply*>(c);
                                     r->status = status;
                                     r->body.assign(b, size);
                                   }};
      rest_->handle(stage_, i, &request, &responder);
      return reply;
    }
    return {404, "no route"};
  }

  void motion(double t, const quat& q) {
    mar_motion_sample s{};
    s.t = t;
    s.q[0] = q.w(), s.q[1] = q.x(), s.q[2] = q.y(), s.q[3] = q.z();
    const Eigen::Matrix3d r = q.toRotationMatrix();
    s.euler[0] = std::atan2(r(2, 1), r(2, 2));
    s.euler[1] = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
    s.euler[2] = std::atan2(r(1, 0), r(0, 0));
    mar_message m{};
    m.type = MAR_MSG_MOTION;
    m.as.motion = &s;
    mar_error e{};
    ASSERT_EQ(stage_->process(stage_, &m, &e), MAR_OK) << e.message;
  }
  void gesture(mar_gesture_kind kind, const char* name, double t, double start, double speed,
               double amplitude) {
    mar_gesture_event g{};
    g.t = t;
    g.kind = kind;
    g.name = name;
    g.start_t = start;
    g.end_t = t;
    g.speed = speed;
    g.duration = t - start;
    g.amplitude = amplitude;
    g.distance = g.threshold = std::nan("");
    mar_message m{};
    m.type = MAR_MSG_GESTURE;
    m.as.gesture = &g;
    mar_error e{};
    ASSERT_EQ(stage_->process(stage_, &m, &e), MAR_OK) << e.message;
  }
  // A mimic "kick" gesture: the hand swings about one axis and back, at a given speed.
  void perform_gesture(double t0, double seconds, double rate_hz = 50.0) {
    const int n = int(seconds * rate_hz);
    for (int i = 0; i <= n; ++i) {
      const double x = double(i) / n;
      motion(t0 + i / rate_hz, quat(Eigen::AngleAxisd(1.2 * std::sin(M_PI * x), vec3::UnitX())) *
                                   quat(Eigen::AngleAxisd(0.3 * std::sin(2 * M_PI * x), vec3::UnitZ())));
    }
  }
  // Plays the hand at rest for `seconds` and returns the frames emitted meanwhile.
  size_t rest_for(double t0, double seconds, double rate_hz = 50.0) {
    const size_t before = host_->poses.size();
    for (int i = 1; i <= int(seconds * rate_hz); ++i) motion(t0 + i / rate_hz, quat::Identity());
    return before;
  }
  // Largest rotation (degrees) of a bone away from its first value in poses[from..to).
  double excursion(int bone, size_t from, size_t to) const {
    const auto& a = host_->poses[from][bone];
    const quat q0(a[0], a[1], a[2], a[3]);
    double worst = 0.0;
    for (size_t i = from; i < to; ++i) {
      const auto& b = host_->poses[i][bone];
      worst = std::max(worst, rotation_distance(q0, quat(b[0], b[1], b[2], b[3])) * deg_per_rad);
    }
    return worst;
  }

  fs::path dir_;
  nlohmann::json extra_params_ = nlohmann::json::object();
  bool expect_create_failure_ = false;
  std::string create_error_;
  std::unique_ptr<test_host> host_;
  const mar_stage_factory* factory_ = nullptr;
  mar_stage* stage_ = nullptr;
  const mar_rest_extension* rest_ = nullptr;
};

const char* kick_mapping = R"({"id": "kick-style", "gesture": "kick", "clip": "kick_", "joints": ["rightLeg"],
  "operation": "blend", "alpha": 0.5, "modulations": {"speed": true, "amplitude": true}})";

TEST_F(SynthesizerStage, DescriptorSkeletonAndClipsFromTheFolder) {
  const mar_stage_descriptor* d = factory_->descriptor(factory_, 0);
  EXPECT_STREQ(d->id, "synthesizer.ica");
  EXPECT_EQ(d->kind, MAR_KIND_SYNTHESIZER);
  EXPECT_EQ(d->accepts, MAR_MASK(MAR_MSG_MOTION) | MAR_MASK(MAR_MSG_GESTURE));
  EXPECT_TRUE(nlohmann::json::parse(d->params_schema).is_object());
  const auto* ext =
      static_cast<const mar_skeleton_extension*>(stage_->get_extension(stage_, MARIONETTE_EXT_SKELETON));
  ASSERT_NE(ext, nullptr);
  EXPECT_EQ(ext->skeleton(stage_)->bone_count, uint32_t(bone_count));
  EXPECT_STREQ(ext->skeleton(stage_)->bones[left_upper_arm].name, "leftUpperArm");
  EXPECT_EQ(stage_->tick_interval, 1.0 / 60);
  const auto clips = nlohmann::json::parse(call("GET", "/api/clips").body);
  ASSERT_EQ(clips["clips"].size(), 2u);
  EXPECT_EQ(clips["clips"][0]["name"], "kick_");
  EXPECT_EQ(clips["clips"][0]["frames"], 358);
  // The joint groups a mapping may name come with the mappings (the skeleton is the daemon's).
  const auto mappings = nlohmann::json::parse(call("GET", "/api/mappings").body);
  EXPECT_EQ(mappings["groups"]["rightLeg"][0], "rightUpperLeg");
  EXPECT_EQ(mappings["groups"]["torsoHead"].size(), 4u);
}

TEST_F(SynthesizerStage, ClipsOverRestArePersisted) {
  std::ifstream in(std::string(MARIONETTE_SHARED_DIR) + "/data/bvh/cmu/02_01.bvh");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(call("POST", "/api/clips?name=walk", text.str()).status, 201);
  EXPECT_EQ(call("POST", "/api/clips?name=walk", text.str()).status, 409);
  EXPECT_EQ(call("POST", "/api/clips", text.str()).status, 400);
  EXPECT_EQ(call("POST", "/api/clips?name=bad%20name", text.str()).status, 400);
  const rest_reply broken =
      call("POST", "/api/clips?name=broken", "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 x\n");
  EXPECT_EQ(broken.status, 422);
  EXPECT_EQ(nlohmann::json::parse(broken.body)["detail"]["line"], 4);
  EXPECT_EQ(nlohmann::json::parse(call("GET", "/api/clips/walk").body)["profile"], "cmu");
  const rest_reply bvh = call("GET", "/api/clips/walk?format=bvh");
  EXPECT_EQ(parse_bvh(bvh.body).frame_count, 343);
  EXPECT_TRUE(fs::exists(dir_ / "data" / "clips" / "walk.bvh"));
  destroy();  // a restart finds the upload again
  create();
  EXPECT_EQ(call("GET", "/api/clips/walk").status, 200);
  EXPECT_EQ(call("DELETE", "/api/clips/kick_").status, 409);  // bundled
  EXPECT_EQ(call("DELETE", "/api/clips/walk").status, 204);
  EXPECT_EQ(call("GET", "/api/clips/walk").status, 404);
  EXPECT_FALSE(fs::exists(dir_ / "data" / "clips" / "walk.bvh"));
}

TEST_F(SynthesizerStage, MappingsAreValidatedAndPersisted) {
  EXPECT_EQ(call("POST", "/api/mappings", kick_mapping).status, 201);
  EXPECT_EQ(call("POST", "/api/mappings", kick_mapping).status, 409);
  EXPECT_EQ(call("POST", "/api/mappings", "{not json").status, 400);
  EXPECT_EQ(
      call("POST", "/api/mappings", R"({"gesture": "kick", "clip": "kick_", "joints": "rightLeg"})").status,
      400);
  EXPECT_EQ(call("POST", "/api/mappings",
                 R"({"gesture": "kick", "clip": "kick_", "joints": ["rightLeg"], "colour": 1})")
                .status,
            400);
  const rest_reply unknown_clip =
      call("POST", "/api/mappings", R"({"gesture": "kick", "clip": "nope", "joints": ["rightLeg"]})");
  EXPECT_EQ(unknown_clip.status, 422);
  EXPECT_EQ(nlohmann::json::parse(unknown_clip.body)["detail"], "clip: no clip named 'nope'");
  const rest_reply unknown_joint =
      call("POST", "/api/mappings", R"({"gesture": "kick", "clip": "kick_", "joints": ["tail"]})");
  EXPECT_EQ(nlohmann::json::parse(unknown_joint.body)["detail"], "joints: unknown group or bone 'tail'");
  EXPECT_EQ(
      call("POST", "/api/mappings", R"({"gesture": "kick", "clip": "kick_", "joints": ["head"], "alpha": 2})")
          .status,
      422);
  EXPECT_EQ(
      call("POST", "/api/mappings", R"({"gesture": "k i", "clip": "kick_", "joints": ["head"]})").status,
      422);
  const rest_reply made =
      call("POST", "/api/mappings",
           R"({"gesture": "punch", "clip": "punch", "joints": ["rightArm", "head"], "operation": "add"})");
  ASSERT_EQ(made.status, 201) << made.body;
  EXPECT_EQ(nlohmann::json::parse(made.body)["id"], "m1");
  EXPECT_EQ(call("PUT", "/api/mappings/m1",
                 R"({"gesture": "punch", "clip": "punch", "joints": ["leftArm"], "alpha": 0.9})")
                .status,
            200);
  EXPECT_EQ(call("PUT", "/api/mappings/zz", R"({"gesture": "punch", "clip": "punch", "joints": ["leftArm"]})")
                .status,
            404);
  EXPECT_EQ(call("DELETE", "/api/clips/kick_").status, 409);
  destroy();
  create();
  const auto all = nlohmann::json::parse(call("GET", "/api/mappings").body)["mappings"];
  ASSERT_EQ(all.size(), 2u);
  const auto m1 = nlohmann::json::parse(call("GET", "/api/mappings/m1").body);
  EXPECT_EQ(m1["joints"], nlohmann::json::array({"leftArm"}));
  EXPECT_EQ(m1["alpha"], 0.9);
  EXPECT_EQ(call("DELETE", "/api/mappings/m1").status, 204);
  EXPECT_EQ(call("GET", "/api/mappings/m1").status, 404);
}

TEST_F(SynthesizerStage, InitialMappingsSeedAnEmptyDataDirOnlyOnce) {
  const fs::path seed = dir_ / "seed.json";
  std::ofstream(seed) << R"({"mappings": [)" << kick_mapping << "]}";
  destroy();
  extra_params_["initial_mappings"] = seed.string();
  create();
  auto all = nlohmann::json::parse(call("GET", "/api/mappings").body)["mappings"];
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0]["id"], "kick-style");
  EXPECT_TRUE(fs::exists(dir_ / "data" / "mappings.json"));
  // The user's deletion survives a restart: the seed is not applied over an existing store.
  EXPECT_EQ(call("DELETE", "/api/mappings/kick-style").status, 204);
  destroy();
  create();
  all = nlohmann::json::parse(call("GET", "/api/mappings").body)["mappings"];
  EXPECT_TRUE(all.empty());
  // A seed that names a missing clip stops the stage, naming the param, the file and the entry.
  destroy();
  fs::remove(dir_ / "data" / "mappings.json");
  std::ofstream(seed) << R"({"mappings": [{"gesture": "kick", "clip": "nope", "joints": ["rightLeg"]}]})";
  expect_create_failure_ = true;
  create();
  EXPECT_EQ(stage_, nullptr);
  EXPECT_EQ(create_error_,
            "initial_mappings: " + seed.string() + ": mappings[0]: \"clip: no clip named 'nope'\"");
  extra_params_["initial_mappings"] = (dir_ / "missing.json").string();
  create();
  EXPECT_EQ(create_error_, "initial_mappings: " + (dir_ / "missing.json").string() + ": no such file");
}

TEST_F(SynthesizerStage, RecognizedGestureMovesTheMappedJointsAndFasterIsDifferent) {
  ASSERT_EQ(call("POST", "/api/mappings", kick_mapping).status, 201);
  // A frame for every motion sample.
  const size_t before = host_->poses.size();
  rest_for(0.0, 1.0);
  EXPECT_EQ(host_->poses.size() - before, 50u);
  const double idle_motion = excursion(right_lower_leg, before, host_->poses.size());

  auto play = [&](double t0, double gesture_s, double speed, double rest_s) {
    perform_gesture(t0, gesture_s);
    gesture(MAR_GESTURE_RECOGNIZED, "kick", t0 + gesture_s, t0, speed, 1.0);
    const size_t from = host_->poses.size();
    rest_for(t0 + gesture_s, rest_s);
    return std::make_pair(from, host_->poses.size());
  };
  // Frames until the right knee stops moving (the clip ended and the return to idle is done).
  auto active_frames = [&](size_t from, size_t to) {
    size_t last = from;
    for (size_t i = from + 1; i < to; ++i) {
      const auto& p = host_->poses[i - 1][right_lower_leg];
      const auto& q = host_->poses[i][right_lower_leg];
      if (rotation_distance(quat(p[0], p[1], p[2], p[3]), quat(q[0], q[1], q[2], q[3])) > 1e-9) last = i;
    }
    return last - from;
  };
  // The kick clip lasts 11.9 s: at speed 1 it plays in full, at speed 2 in half the time.
  const auto [a0, a1] = play(2.0, 1.0, 1.0, 14.0);
  const double knee = excursion(right_lower_leg, a0, a1);
  EXPECT_LT(idle_motion, 1e-9);
  EXPECT_GT(knee, 30.0);  // the kick bends the right knee
  const size_t slow = active_frames(a0, a1);
  EXPECT_LT(slow, a1 - a0 - 10);  // came back to rest before the samples ended
  const auto [b0, b1] = play(18.0, 0.5, 2.0, 9.0);
  const size_t fast = active_frames(b0, b1);
  EXPECT_NEAR(double(fast) / double(slow), 0.5, 0.08) << slow << " vs " << fast;
  EXPECT_GT(excursion(right_lower_leg, b0, b1), 30.0);

  // Quaternions stay continuous in sign.
  for (size_t i = 1; i < host_->poses.size(); ++i)
    for (int b = 0; b < bone_count; ++b) {
      const auto& p = host_->poses[i - 1][b];
      const auto& q = host_->poses[i][b];
      ASSERT_GE(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3], 0.0);
    }
}

// The amplitude feature scales the gesture's components in the synthesis (a mapping with the
// amplitude modulation on): the same gesture recognized with amplitude 2 instead of 1 moves the
// mapped leg measurably differently, and the unmapped bones not at all.
TEST_F(SynthesizerStage, AStrongerGestureChangesTheMappedJointsMotion) {
  ASSERT_EQ(call("POST", "/api/mappings", kick_mapping).status, 201);
  const auto run = [&](double amplitude) {
    rest_for(0.0, 1.0);
    perform_gesture(1.0, 1.0);
    gesture(MAR_GESTURE_RECOGNIZED, "kick", 2.0, 1.0, 1.0, amplitude);
    const size_t from = host_->poses.size();
    rest_for(2.0, 3.0);
    return std::vector<std::vector<std::array<double, 4>>>(host_->poses.begin() + long(from),
                                                           host_->poses.end());
  };
  const auto normal = run(1.0);
  destroy();
  host_->poses.clear();
  host_->times.clear();
  create();
  const auto stronger = run(2.0);
  ASSERT_EQ(normal.size(), stronger.size());
  const auto apart = [&](int bone) {
    double worst = 0.0;
    for (size_t i = 0; i < normal.size(); ++i) {
      const auto& a = normal[i][bone];
      const auto& b = stronger[i][bone];
      worst = std::max(worst, rotation_distance(quat(a[0], a[1], a[2], a[3]), quat(b[0], b[1], b[2], b[3])));
    }
    return worst * deg_per_rad;
  };
  const double leg = std::max(apart(right_upper_leg), apart(right_lower_leg));
  EXPECT_GT(leg, 2.0) << "the right leg's motion differs by " << leg << " degrees at most";
  EXPECT_LT(apart(left_upper_leg), 1e-9);  // not mapped
}

// Partials that lead with a mapped class start its clip early; when the gesture is then
// recognized as a class with no mapping, that preview stops and the leg returns to rest.
TEST_F(SynthesizerStage, APreviewStopsWhenTheGestureIsRecognizedAsAnUnmappedClass) {
  ASSERT_EQ(call("POST", "/api/mappings", kick_mapping).status, 201);
  rest_for(0.0, 1.0);
  const size_t rest_pose = host_->poses.size() - 1;
  perform_gesture(1.0, 0.5);
  gesture(MAR_GESTURE_PARTIAL, "kick", 1.5, 1.0, 1.0, 1.0);
  const size_t previewing = host_->poses.size();
  perform_gesture(1.5, 1.0);
  EXPECT_GT(excursion(right_lower_leg, previewing, host_->poses.size()), 5.0) << "the preview plays";
  gesture(MAR_GESTURE_RECOGNIZED, "wave", 2.5, 1.0, 1.0, 1.0);
  rest_for(2.5, 1.0);  // longer than return_time (0.3 s)
  const auto& a = host_->poses[rest_pose][right_lower_leg];
  const auto& b = host_->poses.back()[right_lower_leg];
  EXPECT_LT(rotation_distance(quat(a[0], a[1], a[2], a[3]), quat(b[0], b[1], b[2], b[3])) * deg_per_rad,
            1e-6);
  // The same partials followed by the mapped class keep the clip playing.
  perform_gesture(3.5, 0.5);
  gesture(MAR_GESTURE_PARTIAL, "kick", 4.0, 3.5, 1.0, 1.0);
  perform_gesture(4.0, 1.0);
  gesture(MAR_GESTURE_RECOGNIZED, "kick", 5.0, 3.5, 1.0, 1.0);
  const size_t recognized = host_->poses.size();
  rest_for(5.0, 1.0);
  EXPECT_GT(excursion(right_lower_leg, recognized, host_->poses.size()), 5.0);
}

// A partial whose prefix is still farther from its class than the class's threshold is only the
// leading guess: it starts no preview. Once the prefix is within the threshold, it does.
TEST_F(SynthesizerStage, OnlyAPartialWithinItsThresholdStartsAPreview) {
  ASSERT_EQ(call("POST", "/api/mappings", kick_mapping).status, 201);
  rest_for(0.0, 1.0);
  perform_gesture(1.0, 0.5);
  const auto partial = [&](double t, double distance) {
    mar_gesture_event g{};
    g.t = g.end_t = t;
    g.kind = MAR_GESTURE_PARTIAL;
    g.name = "kick";
    g.start_t = 1.0;
    g.speed = g.amplitude = 1.0;
    g.distance = distance;
    g.threshold = 2.0;
    mar_message m{};
    m.type = MAR_MSG_GESTURE;
    m.as.gesture = &g;
    mar_error e{};
    ASSERT_EQ(stage_->process(stage_, &m, &e), MAR_OK) << e.message;
  };
  partial(1.5, 3.5);
  const size_t guessed = host_->poses.size();
  rest_for(1.5, 0.5);
  EXPECT_LT(excursion(right_lower_leg, guessed, host_->poses.size()), 1e-6) << "no preview";
  partial(2.0, 1.8);
  const size_t within = host_->poses.size();
  rest_for(2.0, 0.8);
  EXPECT_GT(excursion(right_lower_leg, within, host_->poses.size()), 5.0) << "the preview plays";
}

// The orientation offset turns a bone of the motion its own gesture plays, and nothing else: a
// partial that starts no preview (over its threshold), or one of the next gesture while a clip of
// the last plays, leaves the chest as it would be without it.
TEST_F(SynthesizerStage, APartialThatPlaysNothingTurnsNothing) {
  ASSERT_EQ(call("POST", "/api/mappings",
                 R"({"id": "kick-turn", "gesture": "kick", "clip": "kick_", "joints": ["rightLeg"],
                     "operation": "blend", "alpha": 0.5, "modulations": {"orientation": "chest"}})")
                .status,
            201);
  const auto event = [&](mar_gesture_kind kind, double t, double start, double distance, double yaw) {
    mar_gesture_event g{};
    g.t = g.end_t = t;
    g.kind = kind;
    g.name = "kick";
    g.start_t = start;
    g.speed = g.amplitude = 1.0;
    g.duration = t - start;
    g.distance = distance;
    g.threshold = 2.0;
    g.orientation[2] = yaw;
    mar_message m{};
    m.type = MAR_MSG_GESTURE;
    m.as.gesture = &g;
    mar_error e{};
    ASSERT_EQ(stage_->process(stage_, &m, &e), MAR_OK) << e.message;
  };
  const auto run = [&](bool stray_partials) {
    rest_for(0.0, 1.0);
    perform_gesture(1.0, 1.0);
    event(MAR_GESTURE_RECOGNIZED, 2.0, 1.0, 1.5, 0.4);
    perform_gesture(2.0, 0.3);
    if (stray_partials) event(MAR_GESTURE_PARTIAL, 2.3, 2.0, 1.5, 1.5);  // the next gesture's
    perform_gesture(2.3, 0.7);
    rest_for(3.0, 2.0);  // the clip ends and the avatar returns to idle
    if (stray_partials) event(MAR_GESTURE_PARTIAL, 5.0, 4.5, 3.5, 1.5);  // over its threshold
    rest_for(5.0, 1.0);
    std::vector<std::array<double, 4>> out;
    for (const auto& p : host_->poses) out.push_back(p[chest]);
    return out;
  };
  const auto with_partials = run(true);
  destroy();
  host_->poses.clear();
  host_->times.clear();
  create();  // the mapping was kept in the data dir
  const auto without = run(false);
  ASSERT_EQ(with_partials.size(), without.size());
  for (size_t i = 0; i < without.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(with_partials[i][k], without[i][k], 1e-12) << "pose " << i;
  // and the recognized gesture's own offset did turn the chest while its clip played
  const auto& idle = without.back();
  double turned = 0.0;
  for (const auto& q : without)
    turned = std::max(
        turned, rotation_distance(quat(q[0], q[1], q[2], q[3]), quat(idle[0], idle[1], idle[2], idle[3])));
  EXPECT_GT(turned, 0.3);
}

// Partials of the next gesture arrive while the clip of the one just recognized still plays; a
// speed of 0.5 in them must not slow that clip. Run twice, with and without such a partial: the
// leg's poses are the same.
TEST_F(SynthesizerStage, PartialsOfTheNextGestureLeaveAPlayingClipAlone) {
  ASSERT_EQ(call("POST", "/api/mappings", kick_mapping).status, 201);
  const auto run = [&](bool next_partial) {
    rest_for(0.0, 1.0);
    perform_gesture(1.0, 1.0);
    gesture(MAR_GESTURE_RECOGNIZED, "kick", 2.0, 1.0, 1.0, 1.0);
    const size_t from = host_->poses.size();
    perform_gesture(2.0, 0.3);
    if (next_partial) gesture(MAR_GESTURE_PARTIAL, "kick", 2.3, 2.0, 0.5, 1.0);
    perform_gesture(2.3, 0.7);
    EXPECT_GT(excursion(right_lower_leg, from, host_->poses.size()), 5.0) << "the kick plays";
    std::vector<std::array<double, 4>> leg;
    for (size_t i = from; i < host_->poses.size(); ++i) leg.push_back(host_->poses[i][right_lower_leg]);
    return leg;
  };
  const auto with_partial = run(true);
  destroy();
  host_->poses.clear();
  host_->times.clear();
  create();
  const auto without = run(false);
  ASSERT_EQ(with_partial.size(), without.size());
  for (size_t i = 0; i < without.size(); ++i)
    for (int k = 0; k < 4; ++k) ASSERT_NEAR(with_partial[i][k], without[i][k], 1e-12) << "pose " << i;
}

TEST_F(SynthesizerStage, IdleTickEmitsWhenNoMotionComes) {
  host_->clock = 10.0;
  stage_->tick(stage_, 10.0);
  stage_->tick(stage_, 10.02);
  EXPECT_EQ(host_->poses.size(), 2u);
  motion(1.0, quat::Identity());
  host_->clock = 10.03;
  stage_->tick(stage_, 10.03);  // motion just came: no idle frame
  EXPECT_EQ(host_->poses.size(), 3u);
  stage_->tick(stage_, 10.5);
  EXPECT_EQ(host_->poses.size(), 4u);
  // The last sample's time plus the host time since it came (at host time 10.0).
  EXPECT_NEAR(host_->times.back(), 1.5, 1e-9);
}

TEST_F(SynthesizerStage, PuppetryDrivesAGroupFromTheHandOrientation) {
  ASSERT_EQ(call("POST", "/api/mappings",
                 R"({"id": "arm", "mode": "puppetry", "joints": ["rightArm"], "alpha": 1.0})")
                .status,
            201);
  motion(0.0, quat::Identity());
  motion(0.02, quat(Eigen::AngleAxisd(0.8, vec3::UnitZ())));  // yaw the hand 0.8 rad about up
  const auto& a = host_->poses[0][right_upper_arm];
  const auto& b = host_->poses[1][right_upper_arm];
  EXPECT_NEAR(rotation_distance(quat(a[0], a[1], a[2], a[3]), quat(b[0], b[1], b[2], b[3])), 0.8, 1e-9);
  EXPECT_LT(rotation_distance(quat(host_->poses[1][left_upper_arm][0], host_->poses[1][left_upper_arm][1],
                                   host_->poses[1][left_upper_arm][2], host_->poses[1][left_upper_arm][3]),
                              quat(host_->poses[0][left_upper_arm][0], host_->poses[0][left_upper_arm][1],
                                   host_->poses[0][left_upper_arm][2], host_->poses[0][left_upper_arm][3])),
            1e-12);
}

// POST /api/pose/reset re-centres puppetry: the arm returns to rest over reset_blend, from the
// next sample on; the sensor's second button does a heading reset.
TEST_F(SynthesizerStage, APoseResetReCentresPuppetry) {
  EXPECT_EQ(call("POST", "/api/pose/reset", R"({"mode": "full"})").status, 409);  // no hand yet
  ASSERT_EQ(call("POST", "/api/mappings",
                 R"({"id": "arm", "mode": "puppetry", "joints": ["rightArm"], "alpha": 1.0})")
                .status,
            201);
  motion(0.0, quat::Identity());
  const quat turned(Eigen::AngleAxisd(0.8, vec3::UnitZ()));
  motion(0.02, turned);
  const auto arm = [&](size_t i) {
    const auto& a = host_->poses[0][right_upper_arm];
    const auto& b = host_->poses[i][right_upper_arm];
    return rotation_distance(quat(a[0], a[1], a[2], a[3]), quat(b[0], b[1], b[2], b[3]));
  };
  EXPECT_NEAR(arm(1), 0.8, 1e-9);
  EXPECT_EQ(call("POST", "/api/pose/reset", R"({"mode": "sideways"})").status, 422);
  EXPECT_EQ(call("POST", "/api/pose/reset", R"({"mode": "full", "extra": 1})").status, 422);
  EXPECT_EQ(call("POST", "/api/pose/reset", R"({"mode": 3})").status, 422);
  const auto reply = call("POST", "/api/pose/reset", R"({"mode": "full"})");
  EXPECT_EQ(reply.status, 200) << reply.body;
  motion(0.04, turned);
  EXPECT_LT(arm(2), 0.8);  // the next sample already moves back
  EXPECT_GT(arm(2), 0.6);  // without a jump
  for (int i = 3; i <= 20; ++i) motion(0.02 * i, turned);
  EXPECT_NEAR(arm(host_->poses.size() - 1), 0.0, 1e-9);  // at rest after reset_blend (0.3 s)

  // The second button: a heading reset after another turn.
  const quat again = quat(Eigen::AngleAxisd(0.5, vec3::UnitZ())) * turned;
  motion(0.5, again);
  EXPECT_NEAR(arm(host_->poses.size() - 1), 0.5, 1e-9);
  mar_motion_sample s{};
  s.t = 0.52;
  s.q[0] = again.w(), s.q[1] = again.x(), s.q[2] = again.y(), s.q[3] = again.z();
  s.imu.pressed = 2u;
  s.imu.buttons = 2u;
  mar_message m{};
  m.type = MAR_MSG_MOTION;
  m.as.motion = &s;
  mar_error e{};
  ASSERT_EQ(stage_->process(stage_, &m, &e), MAR_OK);
  for (int i = 1; i <= 20; ++i) motion(0.52 + 0.02 * i, again);
  EXPECT_NEAR(arm(host_->poses.size() - 1), 0.0, 1e-9);

  // The third button: a full reset, which takes a tilt away too (a heading reset keeps it).
  const quat tilted = quat(Eigen::AngleAxisd(0.6, vec3::UnitX())) * again;
  motion(1.0, tilted);
  EXPECT_GT(arm(host_->poses.size() - 1), 0.5);
  s.t = 1.02;
  s.q[0] = tilted.w(), s.q[1] = tilted.x(), s.q[2] = tilted.y(), s.q[3] = tilted.z();
  s.imu.pressed = 4u;
  s.imu.buttons = 4u;
  ASSERT_EQ(stage_->process(stage_, &m, &e), MAR_OK);
  for (int i = 1; i <= 20; ++i) motion(1.02 + 0.02 * i, tilted);
  EXPECT_NEAR(arm(host_->poses.size() - 1), 0.0, 1e-9);
}

}  // namespace
}  // namespace marionette::synthesizer
