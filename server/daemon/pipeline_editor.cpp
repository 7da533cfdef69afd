#include "daemon/pipeline_editor.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <future>

#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>

#include "config/json_schema.hpp"
#include "config/path_params.hpp"
#include "daemon/rest_bridge.hpp"

namespace marionette::daemon {

namespace beast_http = boost::beast::http;
using nlohmann::json;

namespace {

constexpr size_t max_waiting_edits = 8;

std::string kind_name(mar_stage_kind kind) { return std::string(registry::to_string(kind)); }

// Each leaf of the effective params labelled by where it came from: `source` where the source
// params have it (`file` instead when the file has the same value), "default" where neither has.
json label_sources(const json& effective, const json* source, const std::string& label, const json* file) {
  json out = json::object();
  for (const auto& [key, value] : effective.items()) {
    const json* from_source =
        source && source->is_object() && source->contains(key) ? &(*source)[key] : nullptr;
    const json* from_file = file && file->is_object() && file->contains(key) ? &(*file)[key] : nullptr;
    if (value.is_object() && !value.empty() &&
        ((from_source && from_source->is_object()) || (from_file && from_file->is_object())))
      out[key] = label_sources(value, from_source, label, from_file);
    else if (from_source)
      out[key] = from_file && *from_file == *from_source ? "file" : label;
    else
      out[key] = "default";
  }
  return out;
}

http::response invalid_params(const config::schema_error& e) {
  return http::error_response(beast_http::status::unprocessable_entity, "invalid params",
                              json{{"field", e.path}, {"reason", e.message}});
}

}  // namespace

pipeline_editor::pipeline_editor(const config::daemon_config& cfg, const registry::registry& reg,
                                 const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines,
                                 config::overlay overlay)
    : cfg_(cfg),
      reg_(reg),
      pipelines_(pipelines),
      file_(config::overlay_file(cfg)),
      overlay_(std::move(overlay)) {
  thread_ = std::thread([this] { run(); });
}

pipeline_editor::~pipeline_editor() { stop(); }

void pipeline_editor::stop() {
  {
    std::lock_guard lock(jobs_mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  jobs_ready_.notify_all();
  if (thread_.joinable()) thread_.join();
  overlay_writer_.drain();  // every kept edit is on disk, every stage's done called
}

bool pipeline_editor::enqueue(job j) {
  {
    std::lock_guard lock(jobs_mutex_);
    if (stopping_ || jobs_.size() >= max_waiting_edits) return false;
    jobs_.push_back(std::move(j));
  }
  jobs_ready_.notify_one();
  return true;
}

void pipeline_editor::run() {
  for (;;) {
    job next;
    {
      std::unique_lock lock(jobs_mutex_);
      jobs_ready_.wait(lock, [&] { return stopping_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      next = std::move(jobs_.front());
      jobs_.pop_front();
      if (stopping_) {
        lock.unlock();
        next(true);
        continue;
      }
    }
    next(false);
  }
}

pipeline::pipeline* pipeline_editor::find(const std::string& name) const {
  for (const auto& p : pipelines_)
    if (p->name() == name) return p.get();
  return nullptr;
}

std::variant<pipeline_editor::prepared, http::response> pipeline_editor::prepare(
    const pipeline::stage_slot& slot, const std::string& stage, const json& params) const {
  const registry::stage_type* type = reg_.find(stage);
  if (!type)
    return http::error_response(
        beast_http::status::unprocessable_entity, "unknown stage type",
        fmt::format("no loaded plugin provides \"{}\" (GET /api/plugins lists them)", stage));
  // The slot's kind stays: the stages around it were wired for it.
  if (slot.type && slot.type->kind != type->kind)
    return http::error_response(
        beast_http::status::conflict, "wrong kind of stage",
        fmt::format("\"{}\" is a {} stage and {} is a {}: a stage is replaced by one of its own kind",
                    slot.config.id, kind_name(slot.type->kind), type->id, kind_name(type->kind)));
  prepared out{type, params};
  if (auto e = config::validate(type->schema, out.params, "params")) return invalid_params(*e);
  config::resolve_path_params(type->schema, out.params, config::config_folder(cfg_.file));
  return out;
}

json pipeline_editor::stage_answer(pipeline::pipeline& p, const std::string& id) const {
  json body = p.describe();
  for (auto& s : body["stages"])
    if (s["id"] == id) {
      const auto lock = p.lock_layout();
      for (const auto& slot : p.stages())
        if (slot->config.id == id) s["sources"] = sources(p.name(), *slot);
      return {{"pipeline", p.name()}, {"stage", s}};
    }
  return {{"pipeline", p.name()}};
}

pipeline::stage_slot* pipeline_editor::slot_of(pipeline::pipeline& p, const std::string& id) {
  for (const auto& s : p.stages())
    if (s->config.id == id) return s.get();
  return nullptr;
}

http::response pipeline_editor::replace_and_keep(pipeline::pipeline& p, pipeline::stage_slot& slot,
                                                 const std::string& stage, const json& params,
                                                 const std::function<void(config::overlay&)>& change) {
  const std::string& id = slot.config.id;
  std::string old_stage;
  json old_params;
  {
    const auto lock = p.lock_layout();
    old_stage = slot.config.stage;
    old_params = slot.params;
  }
  auto ready = prepare(slot, stage, params);
  if (auto* refused = std::get_if<http::response>(&ready)) return std::move(*refused);
  auto& [type, effective] = std::get<prepared>(ready);
  const auto same_routes = [&slot](const mar_stage& next) { return routes_differ(slot, next); };
  if (auto e = p.replace_stage(id, *type, effective, same_routes)) {
    // A value the stage itself refuses ("params.listen: port ...") names its field as the schema's do.
    const size_t colon = e->message.find(": ");
    if (e->status == 422 && e->message.starts_with("params.") && colon != std::string::npos)
      return invalid_params({e->message.substr(0, colon), e->message.substr(colon + 2)});
    return http::error_response(static_cast<beast_http::status>(e->status), "stage not replaced", e->message);
  }

  // Kept before the answer; a failed write puts the old stage back, so memory stays as the disk.
  std::string failure;
  if (auto failed = keep_and_wait(change)) {
    spdlog::error("[{}/{}] runtime edit not saved: {}", p.name(), id, failed->message);
    failure = failed->public_message;
  }
  if (!failure.empty()) {
    if (const registry::stage_type* back = reg_.find(old_stage))
      if (auto e = p.replace_stage(id, *back, old_params))
        spdlog::error("[{}/{}] could not put the stage back after a failed save: {}", p.name(), id,
                      e->message);
    return http::error_response(beast_http::status::internal_server_error, "edit not saved",
                                fmt::format("{}; the stage is as it was", failure));
  }
  spdlog::info("[{}/{}] now runs {}", p.name(), id, stage);
  return http::json_response(beast_http::status::ok, stage_answer(p, id));
}

http::response pipeline_editor::put_stage(pipeline::pipeline& p, const std::string& id,
                                          const std::string& stage, const json& params) {
  pipeline::stage_slot* slot = slot_of(p, id);
  if (!slot) return http::error_response(beast_http::status::not_found, "no such stage", id);
  return replace_and_keep(p, *slot, stage, params, [&](config::overlay& o) {
    o.pipelines[p.name()][id] = {stage, params, config::utc_now()};
  });
}

http::response pipeline_editor::back_to_file(pipeline::pipeline& p, const std::string& id) {
  pipeline::stage_slot* slot = slot_of(p, id);
  if (!slot) return http::error_response(beast_http::status::not_found, "no such stage", id);
  {
    std::lock_guard lock(overlay_mutex_);
    if (!overlay_.find(p.name(), id))
      return http::error_response(beast_http::status::not_found, "stage not edited", id);
  }
  return replace_and_keep(p, *slot, slot->config.file_stage, slot->config.file_params,
                          [&](config::overlay& o) { o.pipelines[p.name()].erase(id); });
}

json pipeline_editor::sources(const std::string& pipeline, const pipeline::stage_slot& slot) const {
  std::lock_guard lock(overlay_mutex_);
  const config::stage_edit* edit = overlay_.find(pipeline, slot.config.id);
  const json effective = slot.params.is_null() ? slot.config.params : slot.params;
  const json* file = slot.config.file_stage == slot.config.stage ? &slot.config.file_params : nullptr;
  if (!edit)
    return {{"source", "file"},
            {"params", label_sources(effective, &slot.config.file_params, "file", nullptr)}};
  return {{"source", "overlay"},
          {"changed", edit->changed},
          {"file", {{"stage", slot.config.file_stage}, {"params", slot.config.file_params}}},
          {"params", label_sources(effective, &edit->params, "overlay", file)}};
}

void pipeline_editor::keep(const std::function<void(config::overlay&)>& change,
                           std::function<void(const sdk::write_failure*)> done) {
  const std::lock_guard order(order_mutex_);
  std::string text;
  std::shared_ptr<const config::overlay> previous;
  {
    const std::lock_guard lock(overlay_mutex_);
    config::overlay next = overlay_;
    change(next);
    text = next.to_json().dump(2) + "\n";
    previous = std::make_shared<const config::overlay>(std::exchange(overlay_, std::move(next)));
  }
  sdk::write_ticket_ptr ticket;
  try {
    ticket = overlay_writer_.write(file_, std::move(text), [this, previous] {
      const std::lock_guard lock(overlay_mutex_);
      overlay_ = *previous;
    });
  } catch (const sdk::storage_error& e) {  // written inline (the editor has stopped): reverted
    const sdk::write_failure failure{e.what(), e.public_message()};
    done(&failure);
    return;
  }
  ticket->then(std::move(done));
}

std::optional<sdk::write_failure> pipeline_editor::keep_and_wait(
    const std::function<void(config::overlay&)>& change) {
  std::promise<std::optional<sdk::write_failure>> outcome;
  keep(change, [&outcome](const sdk::write_failure* f) {
    outcome.set_value(f ? std::optional<sdk::write_failure>(*f) : std::nullopt);
  });
  return outcome.get_future().get();
}

pipeline::save_result pipeline_editor::patched_params(const pipeline::stage_slot& slot, const json& patch,
                                                      json& file_params) const {
  const config::stage_edit* edit = overlay_.find(slot.owner->name(), slot.config.id);
  file_params = edit ? edit->params : slot.config.file_params;
  if (!file_params.is_object()) file_params = json::object();
  file_params.merge_patch(patch);
  json effective = file_params;
  if (auto e = config::validate(slot.type->schema, effective, "params"))
    return {MAR_BAD_PARAMS, fmt::format("{}: {}", e->path, e->message), {}};
  config::resolve_path_params(slot.type->schema, effective, config::config_folder(cfg_.file));
  return {MAR_OK, {}, std::move(effective)};
}

pipeline::save_result pipeline_editor::save_params(pipeline::stage_slot& slot, const json& patch) {
  const std::string pipeline = slot.owner->name(), id = slot.config.id, stage = slot.config.stage;
  json params;
  pipeline::save_result checked;
  {
    std::lock_guard lock(overlay_mutex_);
    checked = patched_params(slot, patch, params);
  }
  if (checked.status != MAR_OK) return checked;
  // A stage of ABI 1.3 waits for the disk here; save_params_async does not.
  if (auto failed = keep_and_wait([&](config::overlay& o) {
        o.pipelines[pipeline][id] = {stage, params, config::utc_now()};
      })) {
    spdlog::error("[{}/{}] params not saved: {}", pipeline, id, failed->message);
    return {MAR_ERROR, failed->public_message, {}};
  }
  return checked;
}

pipeline::save_result pipeline_editor::save_params_async(pipeline::stage_slot& slot, const json& patch,
                                                         std::function<void(pipeline::save_result)> then) {
  const std::string pipeline = slot.owner->name(), id = slot.config.id, stage = slot.config.stage;
  json params;
  pipeline::save_result checked;
  {
    std::lock_guard lock(overlay_mutex_);
    checked = patched_params(slot, patch, params);
  }
  if (checked.status != MAR_OK) return checked;
  keep(
      [&](config::overlay& o) {
        o.pipelines[pipeline][id] = {stage, params, config::utc_now()};
      },
      [pipeline, id, effective = checked.params, then = std::move(then)](const sdk::write_failure* f) {
        if (!f) return then({MAR_OK, {}, effective});
        spdlog::error("[{}/{}] params not saved: {}", pipeline, id, f->message);
        then({MAR_ERROR, f->public_message, {}});
      });
  return {MAR_OK, {}, {}};
}

void pipeline_editor::add_routes(http::route_table& routes) {
  const auto pipeline_of = [this](const http::request_context& ctx) -> pipeline::pipeline* {
    const auto name = ctx.query_param("pipeline");
    return name ? find(*name) : pipelines_.front().get();
  };
  const auto no_pipeline = [](const http::request_context& ctx) {
    return http::error_response(beast_http::status::not_found, "no such pipeline",
                                ctx.query_param("pipeline").value_or(""));
  };
  const auto busy = [] {
    auto r = http::error_response(
        beast_http::status::service_unavailable, "busy",
        fmt::format("{} pipeline edits are waiting; try again shortly", max_waiting_edits));
    r.set(beast_http::field::retry_after, "1");
    return r;
  };

  routes.add(
      "PUT", "/api/pipeline/stages/{id}", true, "application/json",
      [=, this](const http::request_context& ctx, http::responder respond) {
        pipeline::pipeline* p = pipeline_of(ctx);
        if (!p) return respond(no_pipeline(ctx));
        const std::string id = ctx.params.front().second;
        const json body = sdk::parse_json_or_discarded(ctx.req->body());
        if (body.is_discarded())
          return respond(http::error_response(beast_http::status::bad_request, "invalid JSON",
                                              "the body must be {\"stage\"?: string, \"params\": object}"));
        if (!body.is_object())
          return respond(http::error_response(beast_http::status::bad_request, "invalid edit",
                                              "the body must be an object"));
        for (const auto& [key, value] : body.items())
          if (key != "stage" && key != "params")
            return respond(http::error_response(beast_http::status::bad_request, "invalid edit",
                                                fmt::format("unknown field \"{}\"", key)));
        if (!body.contains("params") || !body["params"].is_object())
          return respond(http::error_response(beast_http::status::bad_request, "invalid edit",
                                              "params: must be an object"));
        if (body.contains("stage") &&
            (!body["stage"].is_string() || body["stage"].get<std::string>().empty()))
          return respond(http::error_response(beast_http::status::bad_request, "invalid edit",
                                              "stage: must be a stage type such as \"sensor.tcp\""));
        std::string stage;
        if (body.contains("stage")) {
          stage = body["stage"].get<std::string>();
        } else {
          const auto lock = p->lock_layout();
          for (const auto& s : p->stages())
            if (s->config.id == id) stage = s->config.stage;
        }
        if (stage.empty())
          return respond(http::error_response(beast_http::status::not_found, "no such stage", id));
        const bool queued = enqueue([this, p, id, stage, params = body["params"], respond](bool cancelled) {
          if (cancelled)
            return respond(
                http::error_response(beast_http::status::service_unavailable, "the server is shutting down"));
          respond(put_stage(*p, id, stage, params));
        });
        if (!queued) respond(busy());
      });
  routes.add("DELETE", "/api/pipeline/stages/{id}/overlay", true, "",
             [=, this](const http::request_context& ctx, http::responder respond) {
               pipeline::pipeline* p = pipeline_of(ctx);
               if (!p) return respond(no_pipeline(ctx));
               const bool queued =
                   enqueue([this, p, id = ctx.params.front().second, respond](bool cancelled) {
                     if (cancelled)
                       return respond(http::error_response(beast_http::status::service_unavailable,
                                                           "the server is shutting down"));
                     respond(back_to_file(*p, id));
                   });
               if (!queued) respond(busy());
             });
  routes.add("GET", "/api/pipeline/overlay", false, "",
             [this](const http::request_context&, http::responder respond) {
               std::lock_guard lock(overlay_mutex_);
               respond(http::json_response(beast_http::status::ok, overlay_.to_json()));
             });
  routes.add("DELETE", "/api/pipeline/overlay", true, "",
             [=, this](const http::request_context& ctx, http::responder respond) {
               pipeline::pipeline* p = pipeline_of(ctx);
               if (!p) return respond(no_pipeline(ctx));
               const bool queued = enqueue([this, p, respond](bool cancelled) {
                 if (cancelled)
                   return respond(http::error_response(beast_http::status::service_unavailable,
                                                       "the server is shutting down"));
                 std::vector<std::string> edited;
                 {
                   std::lock_guard lock(overlay_mutex_);
                   if (auto it = overlay_.pipelines.find(p->name()); it != overlay_.pipelines.end())
                     for (const auto& [id, edit] : it->second) edited.push_back(id);
                 }
                 json restored = json::array();
                 for (const std::string& id : edited) {
                   http::response r = back_to_file(*p, id);
                   if (r.result() != beast_http::status::ok) return respond(std::move(r));
                   restored.push_back(id);
                 }
                 respond(http::json_response(beast_http::status::ok,
                                             {{"pipeline", p->name()}, {"restored", restored}}));
               });
               if (!queued) respond(busy());
             });
}

}  // namespace marionette::daemon
