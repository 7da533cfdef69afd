#include "sinks/pose_replay_source.hpp"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace marionette::sinks {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_pose_replay_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw sdk::bad_params("file: cannot open " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

pose_replay_source::pose_replay_source(sdk::host_ref host, const json& params)
    : stage(host),
      file_(params.value("file", std::string())),
      rate_(params.value("rate", 1.0)),
      loop_(params.value("loop", false)),
      autostart_(params.value("autostart", true)) {
  host.declare("passes");
  host.declare("replayed");
  try {
    recording_ = parse_ndjson(read_pose_replay_file(file_));
  } catch (const recording_error& e) {
    throw sdk::bad_params("file: " + file_ + ": " + e.what());
  }
  if (recording_.frames.empty()) throw sdk::bad_params("file: " + file_ + ": the recording has no pose");
  for (const auto& b : recording_.bones)
    bones_.push_back({b.name.c_str(), b.parent, {b.rest[0], b.rest[1], b.rest[2]}});
  skeleton_ = {static_cast<uint32_t>(bones_.size()), bones_.data()};
  skeleton_ext_.skeleton = [](const mar_stage* s) -> const mar_skeleton* {
    return &static_cast<const pose_replay_source&>(*sdk::detail::box_of(s)->object).skeleton_;
  };

  auto& r = rest();
  r.add("GET", "/api/replays/poses", false, [this](const sdk::http_request&) {
    std::lock_guard lock(mutex_);
    return sdk::http_response::json(describe());
  });
  r.add(
      "POST", "/api/replays/poses/start", true,
      [this](const sdk::http_request& req) {
        const json body = req.body.empty() ? json::object() : req.json();
        if (!body.is_object())
          throw sdk::http_error(422, "invalid replay", "expected {\"rate\"?, \"loop\"?}");
        std::lock_guard lock(mutex_);
        if (body.contains("rate")) {
          const json& rate = body["rate"];
          if (!rate.is_number() || !(rate.get<double>() > 0.0) || rate.get<double>() > 1000.0)
            throw sdk::http_error(422, "invalid rate", "a number over 0, at most 1000");
          rate_ = rate.get<double>();
        }
        if (body.contains("loop")) {
          if (!body["loop"].is_boolean()) throw sdk::http_error(422, "invalid loop", "true or false");
          loop_ = body["loop"].get<bool>();
        }
        playing_ = true;
        ++generation_;
        played_ = 0;
        wake_.notify_all();
        return sdk::http_response::json(describe(), 202);
      },
      "application/json");
  r.add("POST", "/api/replays/poses/stop", true, [this](const sdk::http_request&) {
    std::lock_guard lock(mutex_);
    playing_ = false;
    ++generation_;
    wake_.notify_all();
    return sdk::http_response::json(describe());
  });
}

pose_replay_source::~pose_replay_source() { stop(); }

const void* pose_replay_source::extension(std::string_view id) const {
  return id == MARIONETTE_EXT_SKELETON ? &skeleton_ext_ : nullptr;
}

json pose_replay_source::describe() const {
  return {{"file", file_},
          {"frames", recording_.frames.size()},
          {"bones", recording_.bones.size()},
          {"duration_s", recording_.frames.back().t - recording_.frames.front().t},
          {"playing", playing_},
          {"played", played_},
          {"passes", passes_},
          {"rate", rate_},
          {"loop", loop_}};
}

void pose_replay_source::start() {
  {
    std::lock_guard lock(mutex_);
    playing_ = autostart_;
    quit_ = false;
  }
  host().gauge("playing", autostart_ ? 1.0 : 0.0);
  thread_ = std::thread([this] { run(); });
}

void pose_replay_source::stop() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    wake_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
}

void pose_replay_source::run() {
  std::unique_lock lock(mutex_);
  while (!quit_) {
    wake_.wait(lock, [this] { return quit_ || playing_; });
    if (quit_) break;
    const uint64_t generation = generation_;
    host().gauge("playing", 1.0);
    const bool completed = play_pass(lock, generation, rate_);
    if (!completed || generation != generation_) {
      if (!playing_) host().gauge("playing", 0.0);
      continue;  // stopped, restarted or quitting: the loop looks again
    }
    // The state first, then the counter: whoever sees the pass counted sees it stopped too.
    ++passes_;
    if (loop_) {
      played_ = 0;
    } else {
      playing_ = false;
      host().gauge("playing", 0.0);
    }
    host().count("passes");
  }
}

bool pose_replay_source::play_pass(std::unique_lock<std::mutex>& lock, uint64_t generation, double rate) {
  using clock = std::chrono::steady_clock;
  const clock::time_point begin = clock::now();
  const double t0 = recording_.frames.front().t;
  for (const recorded_frame& frame : recording_.frames) {
    // Each frame at its own offset from the first, so waits do not add up their errors.
    const auto due = begin + std::chrono::duration_cast<clock::duration>(
                                 std::chrono::duration<double>((frame.t - t0) / rate));
    if (wake_.wait_until(lock, due, [&] { return quit_ || generation_ != generation; })) return false;
    ++played_;
    lock.unlock();  // emit may wait on the pipeline's queue: never while holding the settings
    emit_frame(frame);
    lock.lock();
  }
  return !quit_ && generation_ == generation;
}

void pose_replay_source::emit_frame(const recorded_frame& f) {
  mar_pose_frame frame{};
  frame.t = f.t;
  frame.seq = f.seq;
  frame.skeleton = &skeleton_;
  frame.root[0] = f.root[0];
  frame.root[1] = f.root[1];
  frame.root[2] = f.root[2];
  frame.bone_count = static_cast<uint32_t>(f.rotations.size());
  // std::array<double, 4> is laid out as double[4].
  frame.rotations = reinterpret_cast<const double(*)[4]>(f.rotations.data());
  if (host().emit(frame) == MAR_OK) host().count("replayed");
}

}  // namespace marionette::sinks
