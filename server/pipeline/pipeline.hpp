// One pipeline: the graph of stages built from a pipeline_config, and the single executor thread
// on which every message, tick and REST handler of its stages runs (so stage code needs no
// locks). A message emitted by stage i goes, depth first, to every later stage that accepts its
// type and takes input from i (a stage's "inputs", by default every earlier stage), and to the
// observer (the WebSocket broadcaster). Several pipelines may run side by side.
//
// Thread-safety: build/start/stop on the main thread; post() and the accessors from any thread.
#pragma once

#include <marionette/plugin.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "config/config.hpp"
#include "pipeline/stage_counters.hpp"
#include "registry/registry.hpp"
#include "stats/fault_log.hpp"
#include "stats/histogram.hpp"

namespace marionette::pipeline {

// A required stage could not be set up; what() names the file, the stage and the reason.
class startup_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class stage_status { ok, not_found, bad_params, create_failed, start_failed, stopped };
std::string_view to_string(stage_status s);

// One configured stage and its place in the chain.
struct stage_slot {
  config::stage_config config;
  const registry::stage_type* type = nullptr;
  stage_status status = stage_status::ok;
  std::string reason;
  nlohmann::json params;  // effective params (defaults filled in)
  mar_stage* stage = nullptr;
  mar_host host{};
  std::string data_dir;
  stage_counters counters;
  stats::fault_log health_log{10, 60.0};  // bounds the lines about health changes
  std::unique_ptr<boost::asio::steady_timer> tick_timer;
  std::vector<stage_slot*> targets;  // the live stages that take this one's messages, in order
  class pipeline* owner = nullptr;
  size_t index = 0;
};

class pipeline {
 public:
  // Called on the pipeline thread for every message any stage emits, before it goes downstream.
  using observer = std::function<void(const mar_message&, const stage_slot& source)>;

  pipeline(config::pipeline_config config, std::filesystem::path config_file, std::filesystem::path data_dir);
  ~pipeline();
  pipeline(const pipeline&) = delete;
  pipeline& operator=(const pipeline&) = delete;

  // Creates every stage from the registry. Throws startup_error for a required stage that fails;
  // an optional one is recorded with its status and left out of the chain.
  void build(const registry::registry& reg);
  void set_observer(observer fn) { observer_ = std::move(fn); }
  // Starts the executor thread, then every stage (in order). Throws startup_error.
  void start();
  // Stops sources, drains what they queued, stops the executor, then stops and destroys every
  // stage. Idempotent.
  void stop();

  // Runs fn on the pipeline thread. false (and fn not run) when the pipeline is not running.
  bool post(std::function<void()> fn);
  bool running() const { return running_.load(); }

  const std::string& name() const { return config_.name; }
  const std::vector<std::unique_ptr<stage_slot>>& stages() const { return slots_; }
  // The first live stage offering extension `id`, and the extension; {nullptr, nullptr} if none.
  std::pair<stage_slot*, const void*> find_extension(const char* id) const;

  uint64_t queue_dropped() const { return queue_dropped_.load(); }
  uint32_t queue_pending() const { return pending_.load(); }
  uint32_t queue_limit() const { return config_.queue_limit; }
  // From a sensor sample's arrival (its host_t) to each pose it caused being emitted.
  stats::histogram_snapshot sample_to_pose() const { return sample_to_pose_.snapshot(); }

  // {"name", "stages": [...], "queue": {...}} for GET /api/pipeline.
  nlohmann::json describe() const;

  // Host-table entry points (stage_slot* in host_data).
  mar_status emit_from(stage_slot& source, const mar_message& message);

 private:
  void check_wiring() const;
  void wire();  // fills each slot's targets and edges_
  void deliver(size_t from, const mar_message& message);
  void schedule_tick(stage_slot& slot);
  void schedule_rates();
  [[noreturn]] void fail(const stage_slot& slot, const std::string& what) const;

  config::pipeline_config config_;
  std::filesystem::path config_file_;
  std::filesystem::path data_dir_;
  std::vector<std::unique_ptr<stage_slot>> slots_;
  std::vector<stage_slot*> chain_;  // live stages, in order
  observer observer_;
  nlohmann::json edges_ = nlohmann::json::array();  // set by wire() before the thread starts; read-only after

  boost::asio::io_context io_{1};
  std::unique_ptr<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<uint32_t> pending_{0};
  std::atomic<uint64_t> queue_dropped_{0};
  boost::asio::steady_timer rates_timer_{io_};
  double sample_arrived_ = -1.0;  // host_t of the sensor sample being delivered; pipeline thread only
  stats::histogram sample_to_pose_{0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
                                   0.01,    0.025,  0.05,    0.1,    0.25,  1};
  bool stopped_ = false;
};

}  // namespace marionette::pipeline
