// Runtime edits of the running pipelines (DESIGN.md section 6): PUT /api/pipeline/stages/{id}
// replaces a stage's type and params, the overlay routes show and undo the edits, and a stage's
// own mar_host.save_params keeps a change it made itself (a calibration). Every edit is kept in
// the overlay (config/overlay.hpp) before its answer goes out; one that cannot be saved is undone.
//
// Replacements run one at a time on the editor's own thread: creating and starting a stage may
// take a while, and a network thread must not wait for it, nor the pipeline thread.
// Thread-safety: the routes and save_params may be called from any thread.
#pragma once

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>
#include <variant>
#include <vector>

#include <marionette/write_behind.hpp>

#include "config/config.hpp"
#include "config/overlay.hpp"
#include "http/types.hpp"
#include "pipeline/pipeline.hpp"
#include "registry/registry.hpp"

namespace marionette::daemon {

class pipeline_editor {
 public:
  pipeline_editor(const config::daemon_config& cfg, const registry::registry& reg,
                  const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines, config::overlay overlay);
  ~pipeline_editor();
  pipeline_editor(const pipeline_editor&) = delete;
  pipeline_editor& operator=(const pipeline_editor&) = delete;

  // PUT /api/pipeline/stages/{id}, DELETE /api/pipeline/stages/{id}/overlay,
  // GET and DELETE /api/pipeline/overlay.
  void add_routes(http::route_table& routes);
  // Finishes the edit in progress and answers the waiting ones 503. Before the pipelines stop.
  void stop();

  // Where each of a stage's values comes from, for GET /api/pipeline: {"source": "file"|"overlay",
  // "changed", "file": {"stage", "params"} when edited, "params": the params' tree with each leaf
  // "file", "overlay" or "default"}.
  nlohmann::json sources(const std::string& pipeline, const pipeline::stage_slot& slot) const;

  // [pipeline-thread] mar_host.save_params: merges `patch` into the stage's params, validates and
  // saves them; the effective params (defaults filled) on success.
  pipeline::save_result save_params(pipeline::stage_slot& slot, const nlohmann::json& patch);
  // [pipeline-thread] mar_host.save_params_async: checks `patch` as save_params does and answers a
  // refusal at once; otherwise the overlay changes in memory, its file is written on the editor's
  // writer thread, and `then` follows there with the effective params once it is durable, or the
  // error (the overlay is as before then).
  pipeline::save_result save_params_async(pipeline::stage_slot& slot, const nlohmann::json& patch,
                                          std::function<void(pipeline::save_result)> then);

 private:
  using job = std::function<void(bool cancelled)>;
  // Queues a job for the editor thread; false when stopped or too many wait.
  bool enqueue(job j);
  void run();
  pipeline::pipeline* find(const std::string& name) const;
  // The stage type and checked params for a replacement, or the error response.
  struct prepared {
    const registry::stage_type* type = nullptr;
    nlohmann::json params;  // effective: defaults and paths filled in
  };
  std::variant<prepared, http::response> prepare(const pipeline::stage_slot& slot, const std::string& stage,
                                                 const nlohmann::json& params) const;
  static pipeline::stage_slot* slot_of(pipeline::pipeline& p, const std::string& id);
  // [editor-thread] Replaces the stage, then keeps `change` of the overlay on disk; a failed write
  // puts the old stage back. The response to send.
  http::response replace_and_keep(pipeline::pipeline& p, pipeline::stage_slot& slot, const std::string& stage,
                                  const nlohmann::json& params,
                                  const std::function<void(config::overlay&)>& change);
  // [editor-thread] replaces and saves; the response to send.
  http::response put_stage(pipeline::pipeline& p, const std::string& id, const std::string& stage,
                           const nlohmann::json& params);
  http::response back_to_file(pipeline::pipeline& p, const std::string& id);
  nlohmann::json stage_answer(pipeline::pipeline& p, const std::string& id) const;
  // Applies `change` to the overlay in memory and queues the overlay file's write; `done` follows
  // once it is durable (nullptr) or failed (the overlay in memory is put back first). Writes are
  // queued in the order of the changes.
  void keep(const std::function<void(config::overlay&)>& change,
            std::function<void(const sdk::write_failure*)> done);
  // keep(), waiting for the write; the failure, or nullopt. Not on the writer's thread.
  std::optional<sdk::write_failure> keep_and_wait(const std::function<void(config::overlay&)>& change);
  // The params a stage's patch gives, checked; or the refusal. Under overlay_mutex_.
  pipeline::save_result patched_params(const pipeline::stage_slot& slot, const nlohmann::json& patch,
                                       nlohmann::json& file_params) const;

  const config::daemon_config& cfg_;
  const registry::registry& reg_;
  const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines_;
  const std::filesystem::path file_;

  std::mutex order_mutex_;            // held from a change of the overlay to its write's queueing
  mutable std::mutex overlay_mutex_;  // the overlay in memory; never held while waiting
  config::overlay overlay_;
  // Writes the overlay file off the threads that change it; a failure's revert runs on its thread.
  sdk::write_behind overlay_writer_{[](std::function<void()>) { return false; }};

  std::mutex jobs_mutex_;
  std::condition_variable jobs_ready_;
  std::deque<job> jobs_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace marionette::daemon
