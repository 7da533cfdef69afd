// One pipeline: the graph of stages built from a pipeline_config, and the single executor thread
// on which every message, tick and REST handler of its stages runs (so stage code needs no
// locks). A message emitted by stage i goes, depth first, to every later stage that accepts its
// type and takes input from i (a stage's "inputs", by default every earlier stage), and to the
// observer (the WebSocket broadcaster). Several pipelines may run side by side.
//
// A live stage may be replaced while the pipeline runs (replace_stage): the new instance is created
// and started off the pipeline thread, swapped in on it between two messages, and the old one is
// stopped and destroyed after; the other stages keep their state.
//
// Thread-safety: build/start/stop/replace_stage on a control thread (one at a time); post() and
// the accessors from any thread. Readers of the stages' layout (type, params, status) off the
// pipeline thread hold lock_layout().
#pragma once

#include <marionette/plugin.h>

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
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

struct stage_slot;

// The host table of one created stage instance: a slot gets a new one with each replacement, so
// an instance's own type stays attached to what it emits.
struct stage_binding {
  mar_host host{};
  stage_slot* slot = nullptr;
  const registry::stage_type* type = nullptr;
  // save_params_async calls whose done has not been called yet: the instance is not stopped before.
  std::mutex saves_mutex;
  std::condition_variable saves_done;
  std::size_t saves_pending = 0;
  void wait_for_saves() {
    std::unique_lock lock(saves_mutex);
    saves_done.wait(lock, [&] { return saves_pending == 0; });
  }
};

// One configured stage and its place in the chain.
struct stage_slot {
  config::stage_config config;
  const registry::stage_type* type = nullptr;
  stage_status status = stage_status::ok;
  std::string reason;
  nlohmann::json params;  // effective params (defaults filled in)
  mar_stage* stage = nullptr;
  std::unique_ptr<stage_binding> binding;  // the host table of `stage`
  std::string data_dir;
  stage_counters counters;
  // The stage's own time per message in process(), without the later stages it delivered to
  // inside it: 1 us to 100 ms.
  stats::histogram process_seconds{1e-6,   2.5e-6, 5e-6, 1e-5,   2.5e-5, 5e-5, 1e-4,
                                   2.5e-4, 5e-4,   1e-3, 2.5e-3, 5e-3,   1e-2, 0.1};
  stats::fault_log health_log{10, 60.0};  // bounds the lines about health changes
  std::unique_ptr<boost::asio::steady_timer> tick_timer;
  std::vector<stage_slot*> targets;  // the live stages that take this one's messages, in order
  class pipeline* owner = nullptr;
  size_t index = 0;
};

// Why a replacement was refused, for the REST answer (422 bad params, 409 refused or failed to start).
struct replace_error {
  int status = 422;
  std::string message;
};

// What mar_host.save_params gives back: the effective params on success, or the error.
struct save_result {
  mar_status status = MAR_OK;
  std::string message;
  nlohmann::json params;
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

  // Replaces stage `id` by a new instance of `type` created with `params` (validated against the
  // type's schema by the caller, defaults and paths filled in), without stopping the pipeline.
  // `vet` may refuse the created instance before it starts (nullopt accepts). A sensor's old
  // instance is stopped before the new one starts (they may want the same port); if the new one
  // fails to start, the old configuration is set up again. Blocks until done.
  // [control-thread] one replacement at a time; never on the pipeline thread.
  std::optional<replace_error> replace_stage(
      const std::string& id, const registry::stage_type& type, nlohmann::json params,
      const std::function<std::optional<std::string>(const mar_stage&)>& vet = {});
  // Called on the pipeline thread after a replacement is swapped in, before the old instance goes.
  void set_replaced_hook(std::function<void(const stage_slot&)> fn) { replaced_ = std::move(fn); }
  // Keeps a stage's own change of its params (mar_host.save_params); without one set, a stage's
  // call is answered MAR_ERROR. [pipeline-thread] is where it is called.
  void set_params_saver(std::function<save_result(stage_slot&, const nlohmann::json& patch)> fn) {
    params_saver_ = std::move(fn);
  }
  mar_status save_params(stage_slot& slot, const char* patch_json, mar_error* error);
  // mar_host.save_params_async (ABI 1.4): the saver checks the patch and queues its write,
  // returning MAR_BAD_PARAMS (nothing changed, `then` never called) or MAR_OK; `then` follows, from
  // any thread, once the write is durable (with the effective params) or failed. Without one set,
  // a stage's call is answered MAR_ERROR.
  using params_done = std::function<void(mar_status, const std::string&)>;
  using async_params_saver = std::function<save_result(stage_slot&, const nlohmann::json& patch,
                                                       std::function<void(save_result)> then)>;
  void set_async_params_saver(async_params_saver fn) { async_params_saver_ = std::move(fn); }
  mar_status save_params_async(stage_slot& slot, const char* patch_json, params_done done, mar_error* error);
  // mar_host.defer_response (ABI 1.4): turns the responder of the REST request being handled into
  // one that may be answered later from any thread; set by whoever hands requests to the stages.
  using response_deferrer = std::function<const mar_http_responder*(const mar_http_responder*)>;
  void set_response_deferrer(response_deferrer fn) { deferrer_ = std::move(fn); }
  const mar_http_responder* defer_response(const mar_http_responder* responder) const {
    return deferrer_ && io_.get_executor().running_in_this_thread() ? deferrer_(responder) : nullptr;
  }
  // Called on the pipeline thread about once a second (a live view's refresh).
  void set_second_hook(std::function<void()> fn) { each_second_ = std::move(fn); }
  // Held by readers of the slots' type, params, status and stage off the pipeline thread.
  std::unique_lock<std::mutex> lock_layout() const { return std::unique_lock(layout_mutex_); }

  // Runs fn on the pipeline thread. false (and fn not run) when the pipeline is not running; once
  // accepted, fn runs (stop() lets the thread run what was posted before it ends).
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
  // The pipeline thread's time per job posted to it (REST requests, stages' posted work).
  stats::histogram_snapshot posted_seconds() const { return posted_seconds_.snapshot(); }

  // {"name", "stages": [...], "queue": {...}} for GET /api/pipeline.
  nlohmann::json describe() const;

  // Host-table entry points (stage_binding* in host_data).
  mar_status emit_from(stage_binding& source, const mar_message& message);

 private:
  // A created instance of `type` for `slot`, not started; nullptr and `error` filled on failure.
  struct created {
    mar_stage* stage = nullptr;
    std::unique_ptr<stage_binding> binding;
  };
  created create_instance(stage_slot& slot, const registry::stage_type& type, const nlohmann::json& params,
                          mar_error& error);
  // Runs fn on the pipeline thread and waits for it; false when the pipeline is not running.
  bool run_on_pipeline_thread(const std::function<void()>& fn);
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
  std::function<void(const stage_slot&)> replaced_;
  std::function<save_result(stage_slot&, const nlohmann::json&)> params_saver_;
  async_params_saver async_params_saver_;
  response_deferrer deferrer_;
  std::mutex post_mutex_;  // post() against stop(): what was accepted runs before the thread ends
  std::function<void()> each_second_;
  mutable std::mutex layout_mutex_;
  nlohmann::json edges_ = nlohmann::json::array();  // set by wire(), under layout_mutex_

  mutable boost::asio::io_context io_{1};
  std::unique_ptr<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<uint32_t> pending_{0};
  std::atomic<uint64_t> queue_dropped_{0};
  boost::asio::steady_timer rates_timer_{io_};
  double sample_arrived_ = -1.0;  // host_t of the sensor sample being delivered; pipeline thread only
  double nested_seconds_ = 0;
  stats::histogram posted_seconds_{
      1e-5, 2.5e-5, 5e-5,   1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3,
      5e-3, 1e-2,   2.5e-2, 5e-2, 0.1,    1};  // time spent in the deliveries inside the current process()
  stats::histogram sample_to_pose_{0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
                                   0.01,    0.025,  0.05,    0.1,    0.25,  1};
  bool stopped_ = false;
};

}  // namespace marionette::pipeline
