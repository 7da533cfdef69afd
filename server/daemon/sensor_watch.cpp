#include "daemon/sensor_watch.hpp"

#include <chrono>

#include "ws/encode.hpp"

namespace marionette::daemon {

namespace beast_http = boost::beast::http;
using nlohmann::json;

namespace {
double monotonic_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
bool is_sensor(const pipeline::stage_slot& slot) { return slot.type && slot.type->kind == MAR_KIND_SENSOR; }
}  // namespace

sensor_watch::sensor_watch(pipeline::pipeline& p, ws::hub& hub) : pipeline_(p), hub_(hub) {
  for (const auto& slot : p.stages())
    if (is_sensor(*slot)) monitors_[slot.get()] = std::make_unique<sensor_check::sensor_monitor>();
}

void sensor_watch::on_message(const mar_message& m, const pipeline::stage_slot& source) {
  if (m.type != MAR_MSG_IMU) return;
  const auto it = monitors_.find(&source);
  if (it != monitors_.end()) it->second->add(*m.as.imu);
}

void sensor_watch::on_replaced(const pipeline::stage_slot& slot) {
  if (auto it = monitors_.find(&slot); it != monitors_.end())
    it->second->reset();
  else if (is_sensor(slot))
    monitors_[&slot] = std::make_unique<sensor_check::sensor_monitor>();
}

json sensor_watch::report(const std::string& id) {
  for (const auto& [slot, monitor] : monitors_) {
    if (!id.empty() && slot->config.id != id) continue;
    json r = monitor->report(monotonic_now());
    const pipeline::counters_snapshot c = slot->counters.snapshot();
    json dropped = json::object();
    for (const auto& [key, value] : c.named)
      if (key.first == "dropped" && !key.second.empty()) dropped[key.second] = value;
    r["pipeline"] = pipeline_.name();
    r["stage"] = slot->config.id;
    r["stage_type"] = slot->config.stage;
    r["status"] = pipeline::to_string(slot->status);
    r["dropped"] = std::move(dropped);
    return r;
  }
  return nullptr;
}

void sensor_watch::each_second() {
  if (!hub_.wanted(ws::topic::sensor)) return;
  for (const auto& [slot, monitor] : monitors_) {
    json r = report(slot->config.id);
    r["type"] = "sensor";
    hub_.publish(ws::topic::sensor, r.dump(-1, ' ', false, json::error_handler_t::replace));
  }
}

void add_sensor_routes(http::route_table& routes, const std::map<std::string, sensor_watch*>& watches,
                       const std::map<std::string, pipeline::pipeline*>& pipelines,
                       std::string first_pipeline) {
  routes.add(
      "GET", "/api/sensor", false, "",
      [watches, pipelines, first_pipeline](const http::request_context& ctx, http::responder respond) {
        const std::string name = ctx.query_param("pipeline").value_or(first_pipeline);
        const auto w = watches.find(name);
        const auto p = pipelines.find(name);
        if (w == watches.end() || p == pipelines.end())
          return respond(http::error_response(beast_http::status::not_found, "no such pipeline", name));
        const std::string stage = ctx.query_param("stage").value_or("");
        const bool queued = p->second->post([watch = w->second, stage, name, respond] {
          json r = watch->report(stage);
          if (r.is_null())
            return respond(http::error_response(beast_http::status::not_found, "no such sensor stage",
                                                stage.empty() ? name : stage));
          respond(http::json_response(beast_http::status::ok, r));
        });
        if (!queued)
          respond(
              http::error_response(beast_http::status::service_unavailable, "pipeline not running", name));
      });
}

}  // namespace marionette::daemon
