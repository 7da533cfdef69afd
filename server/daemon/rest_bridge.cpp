#include "daemon/rest_bridge.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <iterator>
#include <set>

namespace marionette::daemon {

namespace beast_http = boost::beast::http;

namespace {

http::response stage_response(int status, const char* content_type, const char* body, size_t size) {
  http::response res{static_cast<beast_http::status>(status), 11};
  res.set(beast_http::field::content_type, content_type ? content_type : "application/json");
  res.set(beast_http::field::cache_control, "no-store");
  res.body().assign(body ? body : "", body ? size : 0);
  res.prepare_payload();
  return res;
}

// A request a stage took over with mar_host.defer_response: answered once, later, from any thread.
struct deferred_answer {
  mar_http_responder abi{};
  http::responder respond;
};

void deferred_thunk(void* context, int status, const char* content_type, const char* body, size_t size) {
  std::unique_ptr<deferred_answer> d(static_cast<deferred_answer*>(context));
  d->respond(stage_response(status, content_type, body, size));
}

// The answer of a request being handled inside handle().
struct answer {
  bool given = false;
  int status = 500;
  std::string content_type;
  std::string body;
  const http::responder* respond = nullptr;  // the client's, for a deferral
  bool deferred = false;
};

void respond_thunk(void* context, int status, const char* content_type, const char* body, size_t size) {
  auto& a = *static_cast<answer*>(context);
  if (a.given || a.deferred) return;
  a.given = true;
  a.status = status;
  a.content_type = content_type ? content_type : "application/json";
  a.body.assign(body ? body : "", body ? size : 0);
}

// mar_host.defer_response for the responders handle_on_pipeline_thread gives: the request's
// http::responder moves into a deferred_answer the stage answers through.
const mar_http_responder* defer_answer(const mar_http_responder* responder) {
  if (!responder || responder->respond != &respond_thunk || !responder->context) return nullptr;
  auto& a = *static_cast<answer*>(responder->context);
  if (a.given || a.deferred || !a.respond) return nullptr;
  a.deferred = true;
  auto* later = new deferred_answer{{}, *a.respond};
  later->abi.context = later;
  later->abi.respond = &deferred_thunk;
  return &later->abi;
}

// The stage's route `method pattern` as its current instance offers it: the instance may have been
// replaced since the route was added. {nullptr, 0} when it no longer offers it.
std::pair<const mar_rest_extension*, uint32_t> current_route(const pipeline::stage_slot& slot,
                                                             const std::string& method,
                                                             const std::string& pattern) {
  if (!slot.stage || !slot.stage->get_extension) return {nullptr, 0};
  const auto* ext =
      static_cast<const mar_rest_extension*>(slot.stage->get_extension(slot.stage, MARIONETTE_EXT_REST));
  if (!ext || !ext->handle) return {nullptr, 0};
  for (uint32_t i = 0; i < ext->route_count; ++i)
    if (ext->routes[i].method && ext->routes[i].pattern && method == ext->routes[i].method &&
        pattern == ext->routes[i].pattern)
      return {ext, i};
  return {nullptr, 0};
}

// Hands the request to the stage ([pipeline-thread]) and sends its answer, or leaves it to the
// stage when it deferred it (mar_host.defer_response).
void handle_on_pipeline_thread(pipeline::stage_slot& slot, const std::string& method_pattern,
                               const std::string& route_pattern, const http::request_context& ctx,
                               const http::responder& respond) {
  const auto [ext, route] = current_route(slot, method_pattern, route_pattern);
  if (!ext)
    return respond(http::error_response(beast_http::status::not_found,
                                        "the stage no longer serves this route", slot.config.id));
  const http::request& req = *ctx.req;
  std::vector<const char*> names, values;
  for (const auto& [k, v] : ctx.params) {
    names.push_back(k.c_str());
    values.push_back(v.c_str());
  }
  const std::string method(req.method_string()), target(req.target());
  const std::string content_type(req[beast_http::field::content_type]);
  mar_http_request r{method.c_str(),    target.c_str(),       req.body().data(),
                     req.body().size(), content_type.c_str(), static_cast<uint32_t>(names.size()),
                     names.data(),      values.data()};
  answer a;
  a.respond = &respond;
  mar_http_responder responder{&a, &respond_thunk};
  ext->handle(slot.stage, route, &r, &responder);
  if (a.deferred) return;
  if (!a.given)
    return respond(http::error_response(beast_http::status::internal_server_error, "the stage gave no answer",
                                        slot.config.id));
  respond(stage_response(a.status, a.content_type.c_str(), a.body.data(), a.body.size()));
}

bool route_exists(const http::route_table& routes, const std::string& method, const std::string& pattern) {
  for (const auto& r : routes.routes())
    if (r.method == method && r.pattern == pattern) return true;
  return false;
}

}  // namespace

std::optional<std::string> instance_pattern(std::string_view pipeline, std::string_view stage,
                                            std::string_view pattern) {
  constexpr std::string_view api = "/api/";
  if (!pattern.starts_with(api) || pattern.size() == api.size()) return std::nullopt;
  return fmt::format("/api/pipelines/{}/stages/{}/{}", pipeline, stage, pattern.substr(api.size()));
}

void add_route_listing(http::route_table& routes) {
  if (route_exists(routes, "GET", "/api/routes")) return;
  // The table's routes stay where they are when the table moves into the server.
  const auto* all = &routes.routes();
  routes.add("GET", "/api/routes", false, "", [all](const http::request_context&, http::responder respond) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& r : *all)
      list.push_back({{"method", r.method},
                      {"pattern", r.pattern},
                      {"mutating", r.mutating},
                      {"consumes", r.consumes.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.consumes)},
                      {"stage", r.owner.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.owner)}});
    respond(http::json_response(beast_http::status::ok, {{"routes", std::move(list)}}));
  });
}

namespace {
std::set<std::string> route_names(const mar_stage* stage) {
  std::set<std::string> out;
  if (!stage || !stage->get_extension) return out;
  const auto* ext = static_cast<const mar_rest_extension*>(stage->get_extension(stage, MARIONETTE_EXT_REST));
  if (!ext || !ext->handle) return out;
  for (uint32_t i = 0; i < ext->route_count; ++i) {
    const mar_rest_route& r = ext->routes[i];
    if (r.method && r.pattern)
      out.insert(fmt::format("{} {}{}{}", r.method, r.pattern, r.mutating ? " (token)" : "",
                             r.consumes && *r.consumes ? fmt::format(" ({})", r.consumes) : ""));
  }
  return out;
}
}  // namespace

std::optional<std::string> routes_differ(const pipeline::stage_slot& slot, const mar_stage& next) {
  const std::set<std::string> served = route_names(slot.stage), offered = route_names(&next);
  if (served == offered) return std::nullopt;
  std::vector<std::string> added, gone;
  std::set_difference(offered.begin(), offered.end(), served.begin(), served.end(),
                      std::back_inserter(added));
  std::set_difference(served.begin(), served.end(), offered.begin(), offered.end(), std::back_inserter(gone));
  return fmt::format(
      "the new stage serves other REST routes than the running one (new: {}; gone: {}); routes "
      "are set up at start-up: put the stage in the config file and restart",
      added.empty() ? "none" : fmt::format("{}", fmt::join(added, ", ")),
      gone.empty() ? "none" : fmt::format("{}", fmt::join(gone, ", ")));
}

bool rest_queue::enter() {
  if (pending_.fetch_add(1) >= limit_) {
    pending_.fetch_sub(1);
    refused_.fetch_add(1);
    return false;
  }
  return true;
}

void add_stage_routes(pipeline::pipeline& p, http::route_table& routes, std::shared_ptr<rest_queue> queue) {
  add_route_listing(routes);
  p.set_response_deferrer(&defer_answer);
  for (const auto& owned : p.stages()) {
    pipeline::stage_slot* slot = owned.get();
    if (!slot->stage || !slot->stage->get_extension) continue;
    const auto* ext =
        static_cast<const mar_rest_extension*>(slot->stage->get_extension(slot->stage, MARIONETTE_EXT_REST));
    if (!ext || !ext->handle) continue;
    const std::string owner = fmt::format("{}/{}", p.name(), slot->config.id);
    for (uint32_t i = 0; i < ext->route_count; ++i) {
      const mar_rest_route& route = ext->routes[i];
      if (!route.method || !route.pattern) continue;
      const auto prefixed = instance_pattern(p.name(), slot->config.id, route.pattern);
      if (!prefixed) {
        spdlog::warn("[{}] {} {}: a stage's routes must be under /api/; ignored", owner, route.method,
                     route.pattern);
        continue;
      }
      // Each instance has its own prefix; the short pattern goes to the first stage that offers it.
      std::vector<std::string> patterns{*prefixed};
      if (!route_exists(routes, route.method, route.pattern))
        patterns.insert(patterns.begin(), route.pattern);
      else
        spdlog::info("[{}] {} {} is served by an earlier stage; this one's is {}", owner, route.method,
                     route.pattern, *prefixed);
      pipeline::pipeline* pl = &p;
      const std::string method = route.method, stage_pattern = route.pattern;
      for (const std::string& pattern : patterns) {
        routes.add(
            route.method, pattern, route.mutating != 0, route.consumes ? route.consumes : "",
            [pl, slot, method, stage_pattern, queue](const http::request_context& ctx,
                                                     http::responder respond) {
              if (!queue->enter()) {
                auto r = http::error_response(beast_http::status::service_unavailable, "busy",
                                              fmt::format("{} requests are waiting for the pipeline; "
                                                          "try again shortly",
                                                          queue->limit()));
                r.set(beast_http::field::retry_after, "1");
                return respond(std::move(r));
              }
              auto gone = ctx.watch_hang_up ? ctx.watch_hang_up() : nullptr;
              const bool queued = pl->post([slot, method, stage_pattern, ctx, respond, queue, gone] {
                queue->leave();
                if (gone && gone->load()) return queue->abandoned();  // nobody would read the answer
                handle_on_pipeline_thread(*slot, method, stage_pattern, ctx, respond);
              });
              if (!queued) {
                queue->leave();
                respond(http::error_response(beast_http::status::service_unavailable, "pipeline not running",
                                             pl->name()));
              }
            },
            owner);
      }
    }
  }
}

}  // namespace marionette::daemon
