#include "test_stages.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

namespace {

using marionette::sdk::host_ref;
using nlohmann::json;

// Emits `count` IMU samples (0 = until stopped) at `rate_hz` from its own thread, with t = i/rate
// and seq = i, so a test knows exactly what went in.
class test_source final : public marionette::sdk::stage {
 public:
  static constexpr marionette::sdk::stage_info info{
      "test.source",
      MAR_KIND_SENSOR,
      "1.0.0",
      "emits a known sequence of IMU samples",
      R"({"type":"object","additionalProperties":false,"properties":{
          "rate_hz":{"type":"number","exclusiveMinimum":0,"maximum":100000,"default":100},
          "count":{"type":"integer","minimum":0,"default":0},
          "gyro_z":{"type":"number","default":0.5}}})",
      0,
      MAR_MASK(MAR_MSG_IMU)};

  test_source(host_ref host, const json& params)
      : stage(host),
        rate_(params["rate_hz"].get<double>()),
        count_(params["count"].get<uint64_t>()),
        gyro_z_(params["gyro_z"].get<double>()) {}

  void start() override {
    thread_ = std::thread([this] { run(); });
  }
  void stop() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

 private:
  void run() {
    const auto period = std::chrono::duration<double>(1.0 / rate_);
    auto next = std::chrono::steady_clock::now();
    for (uint64_t i = 0; !stop_ && (count_ == 0 || i < count_); ++i) {
      mar_imu_sample s{};
      s.t = static_cast<double>(i) / rate_;
      s.host_t = host().now();
      s.seq = i;
      s.gyro[2] = gyro_z_;
      s.accel[2] = 9.81;
      s.mag[0] = NAN;
      s.mag[1] = NAN;
      s.mag[2] = NAN;
      s.temperature = NAN;
      host().emit(s);
      next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  }

  double rate_;
  uint64_t count_;
  double gyro_z_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

const mar_bone poser_bones[3] = {
    {"hips", -1, {0, 1, 0}}, {"spine", 0, {0, 0.1, 0}}, {"head", 1, {0, 0.5, 0}}};
const mar_skeleton poser_skeleton{3, poser_bones};
const mar_skeleton* poser_skeleton_of(const mar_stage*) { return &poser_skeleton; }
const mar_skeleton_extension poser_skeleton_ext{&poser_skeleton_of};

// Turns each IMU sample into a pose of a three-bone skeleton whose "head" turns by the sample's
// integrated gyro z, and emits a recognized gesture every `gesture_every` samples.
class test_poser final : public marionette::sdk::stage {
 public:
  static constexpr marionette::sdk::stage_info info{
      "test.poser",
      MAR_KIND_SYNTHESIZER,
      "1.0.0",
      "poses a tiny skeleton from IMU samples",
      R"({"type":"object","additionalProperties":false,"properties":{
          "gesture_every":{"type":"integer","minimum":0,"default":0}}})",
      MAR_MASK(MAR_MSG_IMU) | MAR_MASK(MAR_MSG_MOTION),
      MAR_MASK(MAR_MSG_POSE) | MAR_MASK(MAR_MSG_GESTURE)};

  test_poser(host_ref host, const json& params)
      : stage(host), gesture_every_(params["gesture_every"].get<uint64_t>()) {
    rest().add("GET", "/api/test/state", false, [this](const marionette::sdk::http_request&) {
      return marionette::sdk::http_response::json(
          {{"samples", samples_}, {"last_t", last_t_}, {"slow_handled", slow_handled_}});
    });
    rest().document("/api/test/state", json::parse(R"({"get": {
        "operationId": "getTestState", "summary": "What the poser has seen",
        "responses": {"200": {"description": "counts", "content": {"application/json": {"schema": {
            "type": "object", "properties": {"samples": {"type": "integer"}, "last_t": {"type": "number"},
                                              "slow_handled": {"type": "integer"}}}}}}}}})"));
    // Holds the pipeline thread for {"ms": N} milliseconds: requests queue up behind it.
    rest().add("POST", "/api/test/slow", true, [this](const marionette::sdk::http_request& r) {
      const json body = r.json_object();
      std::this_thread::sleep_for(std::chrono::milliseconds(body.value("ms", 0)));
      ++slow_handled_;
      return marionette::sdk::http_response::json({{"handled", slow_handled_}});
    });
    rest().add(
        "POST", "/api/test/echo/{name}", true,
        [](const marionette::sdk::http_request& r) {
          json body = r.json();
          return marionette::sdk::http_response::json({{"name", r.param("name")}, {"body", body}}, 201);
        },
        "application/json");
  }

  mar_status process(const mar_message& m) override {
    if (m.type != MAR_MSG_IMU) return MAR_OK;
    const mar_imu_sample& s = *m.as.imu;
    ++samples_;
    last_t_ = s.t;
    angle_ += s.gyro[2] * 0.01;
    for (auto& q : rotations_) q[0] = 1, q[1] = q[2] = q[3] = 0;
    rotations_[2][0] = std::cos(angle_ / 2);
    rotations_[2][2] = std::sin(angle_ / 2);
    mar_pose_frame f{};
    f.t = s.t;
    f.seq = samples_;
    f.skeleton = &poser_skeleton;
    f.root[1] = 1.0;
    f.bone_count = 3;
    f.rotations = rotations_;
    host().emit(f);
    if (gesture_every_ && samples_ % gesture_every_ == 0) {
      mar_gesture_candidate c{"wave", 0.5, 1.0};
      mar_gesture_event g{};
      g.t = s.t;
      g.kind = MAR_GESTURE_RECOGNIZED;
      g.name = "wave";
      g.distance = 0.5;
      g.threshold = 1.0;
      g.start_t = s.t - 0.5;
      g.end_t = s.t;
      g.speed = 1.0;
      g.duration = 0.5;
      g.amplitude = 1.0;
      g.sub_segments = 1;
      g.candidate_count = 1;
      g.candidates = &c;
      host().emit(g);
    }
    return MAR_OK;
  }

  const void* extension(std::string_view id) const override {
    if (id == MARIONETTE_EXT_SKELETON) return &poser_skeleton_ext;
    return nullptr;
  }

 private:
  uint64_t gesture_every_;
  uint64_t samples_ = 0;
  uint64_t slow_handled_ = 0;
  double last_t_ = 0;
  double angle_ = 0;
  double rotations_[3][4] = {};
};

// Fails in the step named by `fail_in`: "create" (bad params), "start", "process", "tick", "stop",
// "silently" (process returns an error without a message) or "param_type" (reads fail_in as a
// number, a JSON type error in the constructor).
class test_failing final : public marionette::sdk::stage {
 public:
  static constexpr marionette::sdk::stage_info info{
      "test.failing",
      MAR_KIND_SINK,
      "1.0.0",
      "fails on purpose",
      R"({"type":"object","additionalProperties":false,"required":["fail_in"],"properties":{
          "fail_in":{"enum":["create","start","process","tick","stop","silently","param_type","never"]}}})",
      MAR_MASK(MAR_MSG_IMU) | MAR_MASK(MAR_MSG_POSE),
      0};

  test_failing(host_ref host, const json& params)
      : stage(host), where_(params["fail_in"].get<std::string>()) {
    if (where_ == "create") throw marionette::sdk::bad_params("fail_in: asked to fail in create");
    if (where_ == "param_type") (void)params["fail_in"].get<int>();
  }
  double tick_interval() const override { return where_ == "tick" ? 0.002 : 0.0; }
  void tick(double) override { throw std::runtime_error("asked to fail in tick"); }
  void stop() override {
    if (where_ == "stop") throw std::runtime_error("asked to fail in stop");
  }
  void start() override {
    if (where_ == "start") throw std::runtime_error("asked to fail in start");
  }
  mar_status process(const mar_message&) override {
    if (where_ == "process") throw std::runtime_error("asked to fail in process");
    if (where_ == "silently") return MAR_ERROR;
    return MAR_OK;
  }

 private:
  std::string where_;
};

}  // namespace

MARIONETTE_DEFINE_PLUGIN(test_stages_entry, "marionette-test-stages", "1.0.0", test_source, test_poser,
                         test_failing)
