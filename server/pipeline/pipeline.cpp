#include "pipeline/pipeline.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <fmt/ranges.h>

#include <algorithm>
#include <boost/asio/post.hpp>
#include <chrono>
#include <future>

#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>

#include "config/json_schema.hpp"
#include "config/path_params.hpp"
#include "pipeline/owned_message.hpp"

namespace marionette::pipeline {

using nlohmann::json;
namespace asio = boost::asio;

std::string_view to_string(stage_status s) {
  switch (s) {
    case stage_status::ok:
      return "ok";
    case stage_status::not_found:
      return "not_found";
    case stage_status::bad_params:
      return "bad_params";
    case stage_status::create_failed:
      return "create_failed";
    case stage_status::start_failed:
      return "start_failed";
    case stage_status::stopped:
      return "stopped";
  }
  return "unknown";
}

namespace {

// remove_stale_temporaries() in the stage's data dir and every folder below it.
std::size_t remove_stale_temporaries_under(const std::filesystem::path& dir) {
  std::size_t removed = sdk::remove_stale_temporaries(dir);
  std::error_code ec;
  for (auto it = std::filesystem::recursive_directory_iterator(dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec))
    if (it->is_directory(ec)) removed += sdk::remove_stale_temporaries(it->path());
  return removed;
}

double monotonic_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

stage_binding& binding_of(const mar_host* host) { return *static_cast<stage_binding*>(host->host_data); }
stage_slot& slot_of(const mar_host* host) { return *binding_of(host).slot; }

spdlog::level::level_enum to_spdlog(mar_log_level level) {
  switch (level) {
    case MAR_LOG_TRACE:
      return spdlog::level::trace;
    case MAR_LOG_DEBUG:
      return spdlog::level::debug;
    case MAR_LOG_INFO:
      return spdlog::level::info;
    case MAR_LOG_WARN:
      return spdlog::level::warn;
    case MAR_LOG_ERROR:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}

void host_log(const mar_host* host, mar_log_level level, const char* message) {
  spdlog::log(to_spdlog(level), "[{}/{}] {}", host->pipeline_name, host->stage_id, message ? message : "");
}
mar_status host_emit(const mar_host* host, const mar_message* message) {
  stage_binding& binding = binding_of(host);
  if (!message || !message->as.any) {
    binding.slot->counters.errors.fetch_add(1, std::memory_order_relaxed);
    return MAR_ERROR;
  }
  return binding.slot->owner->emit_from(binding, *message);
}
double host_now(const mar_host*) { return monotonic_now(); }
void host_count(const mar_host* host, const char* name, const char* reason, uint64_t delta) {
  if (!name) return;
  slot_of(host).counters.count(name, reason ? reason : "", delta);
}
void host_gauge(const mar_host* host, const char* name, double value) {
  if (!name) return;
  slot_of(host).counters.gauge(name, value);
}
const void* host_peer_extension(const mar_host* host, const char* id, mar_stage** peer);

// Each change of a stage's health is logged once, and a stage that flaps is bounded to ten
// lines and then one a minute.
void host_health(const mar_host* host, mar_health health, const char* reason) {
  stage_slot& slot = slot_of(host);
  const bool degraded = health == MAR_HEALTH_DEGRADED;
  std::string why = reason && *reason ? reason : "no reason given";
  if (!slot.counters.set_health(degraded, why)) return;
  const auto left_out = slot.health_log.admit(stats::fault_log::monotonic_now());
  if (!left_out) return;
  const std::string more = *left_out ? fmt::format(" ({} earlier changes not logged)", *left_out) : "";
  if (degraded)
    spdlog::warn("[{}/{}] degraded: {}{}", host->pipeline_name, host->stage_id, why, more);
  else
    spdlog::info("[{}/{}] working again{}", host->pipeline_name, host->stage_id, more);
}

mar_status host_save_params(const mar_host* host, const char* patch_json, mar_error* error) {
  stage_slot& slot = slot_of(host);
  return slot.owner->save_params(slot, patch_json, error);
}

mar_status host_save_params_async(const mar_host* host, const char* patch_json,
                                  void (*done)(void* data, mar_status status, const char* message),
                                  void* data, mar_error* error) {
  stage_slot& slot = slot_of(host);
  if (!done) {
    if (error) {
      error->code = MAR_ERROR;
      std::snprintf(error->message, sizeof error->message, "%s", "save_params_async needs a done function");
    }
    return MAR_ERROR;
  }
  stage_binding& binding = binding_of(host);
  {
    const std::lock_guard lock(binding.saves_mutex);
    ++binding.saves_pending;
  }
  const auto finished = [&binding] {
    {
      const std::lock_guard lock(binding.saves_mutex);
      --binding.saves_pending;
    }
    binding.saves_done.notify_all();
  };
  const mar_status status = slot.owner->save_params_async(
      slot, patch_json,
      [done, data, finished](mar_status s, const std::string& message) {
        done(data, s, message.c_str());
        finished();
      },
      error);
  if (status != MAR_OK) finished();
  return status;
}

const mar_http_responder* host_defer_response(const mar_http_responder* responder, const mar_host* host) {
  return slot_of(host).owner->defer_response(responder);
}

mar_status host_post(const mar_host* host, void (*fn)(void* data), void* data) {
  if (!fn) return MAR_ERROR;
  return slot_of(host).owner->post([fn, data] { fn(data); }) ? MAR_OK : MAR_ERROR;
}

bool message_type_known(mar_message_type t) { return t >= MAR_MSG_IMU && t <= MAR_MSG_POSE; }

}  // namespace

pipeline::pipeline(config::pipeline_config config, std::filesystem::path config_file,
                   std::filesystem::path data_dir)
    : config_(std::move(config)), config_file_(std::move(config_file)), data_dir_(std::move(data_dir)) {}

pipeline::~pipeline() { stop(); }

void pipeline::fail(const stage_slot& slot, const std::string& what) const {
  const std::string edited =
      slot.config.edited_in.empty()
          ? ""
          : fmt::format(
                " (its type and params are a runtime edit kept in {}: remove the stage's entry there, "
                "or the file, to start from the config file's)",
                slot.config.edited_in);
  throw startup_error(fmt::format("{}: {} (stage \"{}\", {}): {}{}", config_file_.string(), slot.config.path,
                                  slot.config.id, slot.config.stage, what, edited));
}

pipeline::created pipeline::create_instance(stage_slot& slot, const registry::stage_type& type,
                                            const nlohmann::json& params, mar_error& error) {
  created out;
  out.binding = std::make_unique<stage_binding>();
  out.binding->slot = &slot;
  out.binding->type = &type;
  mar_host& host = out.binding->host;
  host.struct_size = sizeof(mar_host);
  host.host_data = out.binding.get();
  host.log = &host_log;
  host.emit = &host_emit;
  host.now = &host_now;
  host.count = &host_count;
  host.gauge = &host_gauge;
  host.peer_extension = &host_peer_extension;
  host.health = &host_health;
  host.save_params = &host_save_params;
  host.defer_response = [](const mar_host* h, const mar_http_responder* r) {
    return host_defer_response(r, h);
  };
  host.post = &host_post;
  host.save_params_async = &host_save_params_async;
  host.data_dir = slot.data_dir.c_str();
  host.stage_id = slot.config.id.c_str();
  host.pipeline_name = config_.name.c_str();

  const std::string params_text = params.dump();
  const mar_stage_factory* factory = type.module->factory;
  // Said before the call: if the module crashes in create(), the log's last line names it.
  spdlog::info("[{}/{}] creating {} {} from {}", name(), slot.config.id, type.id, type.version,
               type.module->origin);
  out.stage = factory->create(factory, type.index, &host, params_text.c_str(), &error);
  error.message[sizeof error.message - 1] = 0;
  if (!out.stage && !error.message[0])
    std::snprintf(error.message, sizeof error.message, "%s", "create() returned nothing");
  return out;
}

void pipeline::build(const registry::registry& reg) {
  for (size_t i = 0; i < config_.stages.size(); ++i) {
    auto slot = std::make_unique<stage_slot>();
    slot->config = config_.stages[i];
    slot->owner = this;
    slot->index = i;
    slot->type = reg.find(slot->config.stage);
    slots_.push_back(std::move(slot));
  }
  check_wiring();
  for (auto& owned : slots_) {
    stage_slot& slot = *owned;
    const auto set_failed = [&](stage_status status, std::string reason) {
      slot.status = status;
      slot.reason = std::move(reason);
      if (slot.config.required) fail(slot, fmt::format("{}: {}", to_string(status), slot.reason));
      spdlog::warn("[{}/{}] optional stage left out: {}: {}", name(), slot.config.id, to_string(status),
                   slot.reason);
    };

    if (!slot.type) {
      std::string why = "no loaded plugin provides this stage";
      for (const auto& t : reg.stage_types())
        if (t->id == slot.config.stage)
          why = fmt::format("{} offers it but it was refused: {}", t->module->origin, t->reason);
      for (const auto& m : reg.modules())
        if (m->status != registry::module_status::ok)
          why += fmt::format("; {} is {}: {}", m->origin, registry::to_string(m->status), m->reason);
      set_failed(stage_status::not_found, why);
      continue;
    }
    slot.params = slot.config.params;
    if (auto e = config::validate(slot.type->schema, slot.params, slot.config.path + ".params")) {
      set_failed(stage_status::bad_params, fmt::format("{}: {}", e->path, e->message));
      continue;
    }
    config::resolve_path_params(slot.type->schema, slot.params, config::config_folder(config_file_));
    slot.data_dir = (data_dir_ / config_.name / slot.config.id).string();
    std::error_code ec;
    std::filesystem::create_directories(slot.data_dir, ec);
    if (ec) {
      set_failed(stage_status::create_failed,
                 fmt::format("cannot create data dir {}: {}", slot.data_dir, ec.message()));
      continue;
    }
    // A daemon killed mid-write leaves the temporary file of an atomic write behind; the target
    // itself is intact (old or new content), so the leftover is only clutter.
    if (const std::size_t stale = remove_stale_temporaries_under(slot.data_dir))
      spdlog::info("stage {}: removed {} temporary file(s) left by an interrupted write", slot.config.id,
                   stale);

    mar_error error{};
    created made = create_instance(slot, *slot.type, slot.params, error);
    if (!made.stage) {
      const bool params = error.code == MAR_BAD_PARAMS;
      // A stage's own "field: why" gets the field's place in the config, as the schema's errors have.
      set_failed(params ? stage_status::bad_params : stage_status::create_failed,
                 params ? fmt::format("{}.params.{}", slot.config.path, error.message) : error.message);
      continue;
    }
    slot.stage = made.stage;
    slot.binding = std::move(made.binding);
    chain_.push_back(&slot);
    spdlog::debug("[{}/{}] {} ready", name(), slot.config.id, slot.type->id);
  }
}

// A stage that names its inputs must be able to receive something from them: a config that wires
// a recognizer to the sensor (imu into a stage that takes motion) is a mistake in the file.
void pipeline::check_wiring() const {
  for (const auto& slot : slots_) {
    if (!slot->config.inputs || slot->config.inputs->empty() || !slot->type) continue;
    uint32_t offered = 0;
    bool all_known = true;
    for (const std::string& id : *slot->config.inputs)
      for (const auto& other : slots_)
        if (other->config.id == id) {
          if (other->type)
            offered |= other->type->emits;
          else
            all_known = false;
        }
    if (!all_known || (offered & slot->type->accepts)) continue;
    throw startup_error(fmt::format(
        "{}: {}.inputs: {} emit{} {} and {} accepts {}: it would receive nothing", config_file_.string(),
        slot->config.path, fmt::join(*slot->config.inputs, ", "), slot->config.inputs->size() == 1 ? "s" : "",
        offered ? registry::message_type_names(offered).dump() : "nothing", slot->config.stage,
        registry::message_type_names(slot->type->accepts).dump()));
  }
}

// Who delivers to whom, among the stages that are running: each stage's targets are the later live
// stages that take input from it (their "inputs" name it, or they name none) and accept a type it
// may emit.
void pipeline::wire() {
  const std::lock_guard lock(layout_mutex_);
  edges_ = json::array();
  for (stage_slot* source : chain_) {
    source->targets.clear();
    for (stage_slot* target : chain_) {
      if (target->index <= source->index || !target->stage->process) continue;
      if (!(target->type->accepts & source->type->emits)) continue;
      const auto& inputs = target->config.inputs;
      if (inputs && std::find(inputs->begin(), inputs->end(), source->config.id) == inputs->end()) continue;
      source->targets.push_back(target);
      edges_.push_back(
          {{"from", source->config.id},
           {"to", target->config.id},
           {"types", registry::message_type_names(source->type->emits & target->type->accepts)}});
    }
  }
}

void pipeline::start() {
  for (size_t i = 0; i < chain_.size(); ++i) {
    stage_slot& slot = *chain_[i];
    if (!slot.stage->start) continue;
    mar_error error{};
    if (slot.stage->start(slot.stage, &error) == MAR_OK) continue;
    error.message[sizeof error.message - 1] = 0;
    slot.status = stage_status::start_failed;
    slot.reason = error.message[0] ? error.message : "start() failed";
    if (slot.config.required) {
      for (size_t j = 0; j < i; ++j)
        if (chain_[j]->stage->stop) chain_[j]->stage->stop(chain_[j]->stage);
      fail(slot, fmt::format("start_failed: {}", slot.reason));
    }
    spdlog::warn("[{}/{}] optional stage left out: start failed: {}", name(), slot.config.id, slot.reason);
    if (slot.stage->destroy) slot.stage->destroy(slot.stage);
    slot.stage = nullptr;
    chain_.erase(chain_.begin() + static_cast<long>(i--));
  }
  wire();
  work_ = std::make_unique<asio::executor_work_guard<asio::io_context::executor_type>>(io_.get_executor());
  running_ = true;
  for (stage_slot* slot : chain_)
    if (slot->stage->tick && slot->stage->tick_interval > 0) schedule_tick(*slot);
  schedule_rates();
  thread_ = std::thread([this] {
    try {
      io_.run();
    } catch (const std::exception& e) {
      spdlog::critical("[{}] pipeline thread stopped by an exception: {}", name(), e.what());
    }
  });
}

void pipeline::schedule_tick(stage_slot& slot) {
  if (!slot.tick_timer) slot.tick_timer = std::make_unique<asio::steady_timer>(io_);
  slot.tick_timer->expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(slot.stage->tick_interval)));
  slot.tick_timer->async_wait([this, &slot](const boost::system::error_code& ec) {
    // A replacement may have come between the timer firing and this handler.
    if (ec || !running_ || !slot.stage || !slot.stage->tick) return;
    slot.stage->tick(slot.stage, monotonic_now());
    schedule_tick(slot);
  });
}

void pipeline::schedule_rates() {
  rates_timer_.expires_after(std::chrono::seconds(1));
  rates_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || !running_) return;
    const double now = monotonic_now();
    for (auto& slot : slots_) slot->counters.update_rates(now);
    if (each_second_) each_second_();
    schedule_rates();
  });
}

void pipeline::stop() {
  if (stopped_) return;
  stopped_ = true;
  const bool was_running = running_.load();
  // Sources first: once their threads are joined nothing new is queued.
  for (stage_slot* slot : chain_)
    if (slot->type->kind == MAR_KIND_SENSOR && slot->stage->stop) {
      slot->stage->stop(slot->stage);
      slot->status = stage_status::stopped;
    }
  if (was_running) {
    // Drain what the sources queued, then let the executor finish.
    std::promise<void> drained;
    asio::post(io_, [&] {
      rates_timer_.cancel();
      for (auto& slot : slots_)
        if (slot->tick_timer) slot->tick_timer->cancel();
      drained.set_value();
    });
    drained.get_future().wait();
    {
      const std::lock_guard lock(post_mutex_);
      running_ = false;
    }
    work_.reset();
    if (thread_.joinable()) thread_.join();
  }
  for (stage_slot* slot : chain_)
    if (slot->binding) slot->binding->wait_for_saves();  // a stage's done calls come before its stop
  for (stage_slot* slot : chain_)
    if (slot->status != stage_status::stopped && slot->stage->stop) {
      slot->stage->stop(slot->stage);
      slot->status = stage_status::stopped;
    }
  for (auto it = chain_.rbegin(); it != chain_.rend(); ++it) {
    stage_slot* slot = *it;
    slot->tick_timer.reset();
    if (slot->stage->destroy) slot->stage->destroy(slot->stage);
    slot->stage = nullptr;
  }
  chain_.clear();
  spdlog::info("[{}] pipeline stopped", name());
}

bool pipeline::post(std::function<void()> fn) {
  const std::lock_guard lock(post_mutex_);
  if (!running_) return false;
  // Timed: what a REST request or a stage's own work holds the pipeline thread for, the samples
  // waiting meanwhile.
  asio::post(io_, [this, fn = std::move(fn)] {
    const double started = monotonic_now();
    fn();
    posted_seconds_.observe(monotonic_now() - started);
  });
  return true;
}

mar_status pipeline::save_params(stage_slot& slot, const char* patch_json, mar_error* error) {
  const auto refuse = [error](mar_status code, const std::string& why) {
    if (error) {
      error->code = code;
      std::snprintf(error->message, sizeof error->message, "%s", why.c_str());
    }
    return code;
  };
  if (!io_.get_executor().running_in_this_thread())
    return refuse(MAR_ERROR, "save_params is a pipeline-thread call");
  if (!params_saver_) return refuse(MAR_ERROR, "this host does not keep params");
  const json patch = sdk::parse_json_or_discarded(patch_json ? patch_json : "");
  if (!patch.is_object()) return refuse(MAR_BAD_PARAMS, "the patch must be a JSON object");
  save_result saved = params_saver_(slot, patch);
  if (saved.status != MAR_OK) return refuse(saved.status, saved.message);
  const std::lock_guard lock(layout_mutex_);
  slot.params = std::move(saved.params);
  return MAR_OK;
}

mar_status pipeline::save_params_async(stage_slot& slot, const char* patch_json, params_done done,
                                       mar_error* error) {
  const auto refuse = [error](mar_status code, const std::string& why) {
    if (error) {
      error->code = code;
      std::snprintf(error->message, sizeof error->message, "%s", why.c_str());
    }
    return code;
  };
  if (!io_.get_executor().running_in_this_thread())
    return refuse(MAR_ERROR, "save_params_async is a pipeline-thread call");
  if (!async_params_saver_) return refuse(MAR_ERROR, "this host does not keep params");
  const json patch = sdk::parse_json_or_discarded(patch_json ? patch_json : "");
  if (!patch.is_object()) return refuse(MAR_BAD_PARAMS, "the patch must be a JSON object");
  // The effective params become the slot's once durable, if the same instance is still there.
  const mar_stage* instance = slot.stage;
  save_result queued =
      async_params_saver_(slot, patch, [this, &slot, instance, done = std::move(done)](save_result saved) {
        if (saved.status == MAR_OK) {
          const std::lock_guard lock(layout_mutex_);
          if (slot.stage == instance) slot.params = std::move(saved.params);
        }
        done(saved.status, saved.message);
      });
  if (queued.status != MAR_OK) return refuse(queued.status, queued.message);
  return MAR_OK;
}

bool pipeline::run_on_pipeline_thread(const std::function<void()>& fn) {
  std::promise<void> done;
  if (!post([&] {
        fn();
        done.set_value();
      }))
    return false;
  done.get_future().wait();
  return true;
}

std::optional<replace_error> pipeline::replace_stage(
    const std::string& id, const registry::stage_type& type, nlohmann::json params,
    const std::function<std::optional<std::string>(const mar_stage&)>& vet) {
  const auto found =
      std::find_if(slots_.begin(), slots_.end(), [&](const auto& s) { return s->config.id == id; });
  if (found == slots_.end())
    return replace_error{404, fmt::format("pipeline {} has no stage \"{}\"", name(), id)};
  if (!running_) return replace_error{409, fmt::format("pipeline {} is not running", name())};
  stage_slot& slot = **found;
  if (slot.config.inputs && !slot.config.inputs->empty()) {
    uint32_t offered = 0;
    for (const std::string& input : *slot.config.inputs)
      for (const auto& other : slots_)
        if (other->config.id == input && other->type) offered |= other->type->emits;
    if (!(offered & type.accepts))
      return replace_error{
          422,
          fmt::format("{} accepts {} and its inputs ({}) emit {}: it would receive nothing", type.id,
                      registry::message_type_names(type.accepts).dump(), fmt::join(*slot.config.inputs, ", "),
                      registry::message_type_names(offered).dump())};
  }
  if (slot.data_dir.empty()) {  // a stage left out at start-up never had one
    slot.data_dir = (data_dir_ / config_.name / slot.config.id).string();
    std::error_code ec;
    std::filesystem::create_directories(slot.data_dir, ec);
    if (ec)
      return replace_error{409, fmt::format("cannot create data dir {}: {}", slot.data_dir, ec.message())};
  }

  mar_error error{};
  // The counters start again with the instance that will report into them (the old one's last
  // messages may still count).
  const counters_snapshot before = slot.counters.snapshot();
  slot.counters.reset();
  created made = create_instance(slot, type, params, error);
  if (!made.stage) {
    slot.counters.restore(before);
    if (error.code == MAR_BAD_PARAMS) return replace_error{422, fmt::format("params.{}", error.message)};
    return replace_error{409, fmt::format("create failed: {}", error.message)};
  }
  const auto discard = [](created& c) {
    if (c.stage->destroy) c.stage->destroy(c.stage);
    c.stage = nullptr;
  };
  if (vet)
    if (auto why = vet(*made.stage)) {
      discard(made);
      slot.counters.restore(before);
      return replace_error{409, *why};
    }

  // Swaps `next` into the slot between two messages; returns the instance it replaced.
  const auto swap_in = [&](created& next, const registry::stage_type& next_type, const json& next_params) {
    created previous;
    run_on_pipeline_thread([&] {
      {
        const std::lock_guard lock(layout_mutex_);
        previous.stage = slot.stage;
        previous.binding = std::move(slot.binding);
        slot.stage = next.stage;
        slot.binding = std::move(next.binding);
        slot.type = &next_type;
        slot.params = next_params;
        slot.config.stage = next_type.id;
        slot.config.params = next_params;
        slot.status = stage_status::ok;
        slot.reason.clear();
        if (std::find(chain_.begin(), chain_.end(), &slot) == chain_.end()) {
          const auto at = std::find_if(chain_.begin(), chain_.end(),
                                       [&](stage_slot* s) { return s->index > slot.index; });
          chain_.insert(at, &slot);
        }
      }
      wire();
      if (slot.tick_timer) slot.tick_timer->cancel();
      if (slot.stage->tick && slot.stage->tick_interval > 0) schedule_tick(slot);
      if (replaced_) replaced_(slot);
    });
    next.stage = nullptr;
    return previous;
  };

  const bool is_sensor = type.kind == MAR_KIND_SENSOR;
  mar_stage* old = slot.stage;
  const registry::stage_type* old_type = slot.type;
  const json old_params = slot.params;
  // A source goes first: the new one may listen on the same port. What it queued is still delivered.
  if (is_sensor && old && old->stop) old->stop(old);
  if (made.stage->start) {
    mar_error start_error{};
    if (made.stage->start(made.stage, &start_error) != MAR_OK) {
      start_error.message[sizeof start_error.message - 1] = 0;
      const std::string why = start_error.message[0] ? start_error.message : "start() failed";
      discard(made);
      slot.counters.restore(before);
      if (is_sensor && old) {
        // The old source is stopped for good: set its configuration up again.
        mar_error again_error{};
        created again = create_instance(slot, *old_type, old_params, again_error);
        if (again.stage && (!again.stage->start || again.stage->start(again.stage, &again_error) == MAR_OK)) {
          created stopped = swap_in(again, *old_type, old_params);
          if (stopped.stage && stopped.stage->destroy) stopped.stage->destroy(stopped.stage);
        } else {
          if (again.stage) discard(again);
          const std::lock_guard lock(layout_mutex_);
          slot.status = stage_status::start_failed;
          slot.reason = fmt::format("restarting it after a failed replacement: {}", again_error.message);
          spdlog::error("[{}/{}] {}", name(), slot.config.id, slot.reason);
        }
      }
      return replace_error{409, fmt::format("start failed: {}", why)};
    }
  }
  created previous = swap_in(made, type, params);
  if (previous.binding) previous.binding->wait_for_saves();  // its done calls come before its stop
  if (previous.stage) {
    if (!is_sensor && previous.stage->stop) previous.stage->stop(previous.stage);
    if (previous.stage->destroy) previous.stage->destroy(previous.stage);
  }
  spdlog::info("[{}/{}] now {} {}", name(), slot.config.id, type.id, type.version);
  return std::nullopt;
}

mar_status pipeline::emit_from(stage_binding& binding, const mar_message& message) {
  stage_slot& source = *binding.slot;
  if (!message_type_known(message.type) || !(binding.type->emits & MAR_MASK(message.type))) {
    source.counters.count("errors", "undeclared_message_type", 1);
    return MAR_ERROR;
  }
  if (io_.get_executor().running_in_this_thread()) {
    source.counters.emitted.fetch_add(1, std::memory_order_relaxed);
    deliver(source.index, message);
    return MAR_OK;
  }
  // From a source's own thread: copy and queue, bounded. A message the full queue refused is
  // counted as dropped, not as emitted: a source that retries it would count it twice.
  if (pending_.fetch_add(1) >= config_.queue_limit) {
    pending_.fetch_sub(1);
    queue_dropped_.fetch_add(1);
    source.counters.count("dropped", "queue_full", 1);
    return MAR_DROPPED;
  }
  source.counters.emitted.fetch_add(1, std::memory_order_relaxed);
  asio::post(io_, [this, index = source.index, copy = owned_message(message)]() mutable {
    pending_.fetch_sub(1);
    deliver(index, copy.view());
  });
  return MAR_OK;
}

void pipeline::deliver(size_t from, const mar_message& message) {
  stage_slot& source = *slots_[from];
  if (observer_) observer_(message, source);
  // Sample to pose: delivery is depth first, so a pose emitted while a sensor's sample is being
  // delivered was caused by it; its age is the time from the sample's arrival (host_t).
  if (message.type == MAR_MSG_POSE && sample_arrived_ >= 0.0)
    sample_to_pose_.observe(monotonic_now() - sample_arrived_);
  const double outer_arrival = sample_arrived_;
  if (message.type == MAR_MSG_IMU && source.type->kind == MAR_KIND_SENSOR)
    sample_arrived_ = message.as.imu->host_t;
  struct restore {
    double& slot;
    double value;
    ~restore() { slot = value; }
  } restore_arrival{sample_arrived_, outer_arrival};
  const uint32_t mask = MAR_MASK(message.type);
  for (stage_slot* slot : source.targets) {
    if (!(slot->type->accepts & mask)) continue;
    slot->counters.received.fetch_add(1, std::memory_order_relaxed);
    mar_error error{};
    // Delivery is depth first: what the stage emits is processed inside its call, and is timed
    // as the later stages' own.
    const double outer_nested = nested_seconds_;
    nested_seconds_ = 0;
    const double started = monotonic_now();
    const mar_status status = slot->stage->process(slot->stage, &message, &error);
    const double elapsed = monotonic_now() - started;
    slot->process_seconds.observe(std::max(0.0, elapsed - nested_seconds_));
    nested_seconds_ = outer_nested + elapsed;
    if (status == MAR_OK) continue;
    if (status == MAR_DROPPED) {
      slot->counters.dropped.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    error.message[sizeof error.message - 1] = 0;
    const uint64_t n = slot->counters.errors.fetch_add(1, std::memory_order_relaxed) + 1;
    const char* what = error.message[0] ? error.message : "process() returned an error without a message";
    slot->counters.set_last_error(what);
    // The first error, then one line per thousand, so a broken stream cannot flood the log.
    if (n == 1 || n % 1000 == 0)
      spdlog::warn("[{}/{}] process failed ({} so far): {}", name(), slot->config.id, n, what);
  }
}

std::pair<stage_slot*, const void*> pipeline::find_extension(const char* id) const {
  for (stage_slot* slot : chain_)
    if (slot->stage && slot->stage->get_extension)
      if (const void* ext = slot->stage->get_extension(slot->stage, id)) return {slot, ext};
  return {nullptr, nullptr};
}

namespace {
const void* host_peer_extension(const mar_host* host, const char* id, mar_stage** peer) {
  stage_slot& self = slot_of(host);
  const auto& slots = self.owner->stages();
  // Nearest upstream first, then downstream.
  std::vector<stage_slot*> order;
  for (size_t i = self.index; i-- > 0;) order.push_back(slots[i].get());
  for (size_t i = self.index + 1; i < slots.size(); ++i) order.push_back(slots[i].get());
  for (stage_slot* s : order) {
    if (!s->stage || !s->stage->get_extension) continue;
    if (const void* ext = s->stage->get_extension(s->stage, id)) {
      if (peer) *peer = s->stage;
      return ext;
    }
  }
  return nullptr;
}
}  // namespace

json pipeline::describe() const {
  const std::lock_guard lock(layout_mutex_);
  json stages = json::array();
  for (const auto& slot : slots_) {
    const counters_snapshot c = slot->counters.snapshot();
    json named = json::object();
    for (const auto& [key, value] : c.named) {
      if (key.second.empty())
        named[key.first]["total"] = value;
      else
        named[key.first][key.second] = value;
    }
    stages.push_back({
        {"id", slot->config.id},
        {"stage", slot->config.stage},
        {"kind", slot->type ? json(registry::to_string(slot->type->kind)) : json(nullptr)},
        {"version", slot->type ? json(slot->type->version) : json(nullptr)},
        {"status", to_string(slot->status)},
        {"reason", slot->reason.empty() ? json(nullptr) : json(slot->reason)},
        {"required", slot->config.required},
        {"inputs", slot->config.inputs ? json(*slot->config.inputs) : json(nullptr)},
        {"params", slot->params.is_null() ? slot->config.params : slot->params},
        {"counters",
         {{"received", c.received}, {"emitted", c.emitted}, {"dropped", c.dropped}, {"errors", c.errors}}},
        {"rates", {{"received_per_s", c.received_rate}, {"emitted_per_s", c.emitted_rate}}},
        {"details", named},
        {"gauges", c.gauges},
        {"last_error", c.last_error.empty() ? json(nullptr) : json(c.last_error)},
        {"health",
         {{"state", c.degraded ? "degraded" : "ok"},
          {"reason", c.degraded ? json(c.health_reason) : json(nullptr)}}},
    });
  }
  return {
      {"name", config_.name},
      {"running", running_.load()},
      {"stages", std::move(stages)},
      {"edges", edges_},
      {"queue",
       {{"pending", pending_.load()}, {"limit", config_.queue_limit}, {"dropped", queue_dropped_.load()}}}};
}

}  // namespace marionette::pipeline
