#include "daemon/daemon.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <future>
#include <iostream>
#include <map>
#include <optional>
#include <thread>

#include "config/config.hpp"
#include "config/overlay.hpp"
#include "daemon/metrics.hpp"
#include "daemon/openapi_document.hpp"
#include "daemon/own_files.hpp"
#include "daemon/pipeline_editor.hpp"
#include "daemon/rest_bridge.hpp"
#include "daemon/sensor_watch.hpp"
#include "daemon/serial_ports.hpp"
#include "daemon/served_openapi.hpp"
#include "http/server.hpp"
#include "pipeline/pipeline.hpp"
#include "registry/registry.hpp"
#include "ws/encode.hpp"
#include "ws/hub.hpp"

namespace marionette::daemon {

namespace asio = boost::asio;
namespace beast_http = boost::beast::http;
using nlohmann::json;

namespace {

double monotonic_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Everything one daemon owns, in the order it must be torn down (members destroy bottom-up:
// network first, then pipelines, then hubs, then the registry that holds the modules' code).
struct daemon_state {
  config::daemon_config cfg;
  registry::registry reg;
  std::vector<std::unique_ptr<ws::hub>> hubs;
  std::vector<std::unique_ptr<sensor_watch>> watches;  // one per pipeline, fed by its observer
  std::vector<std::unique_ptr<pipeline::pipeline>> pipelines;
  std::map<std::string, std::shared_ptr<rest_queue>> rest_queues;  // by pipeline name
  std::unique_ptr<pipeline_editor> editor;                         // replaces stages of the pipelines
  std::unique_ptr<asio::io_context> ioc;
  std::unique_ptr<http::server> server;
  std::vector<std::thread> threads;
  std::string openapi;  // the served document, made once the pipelines are built
  double started = monotonic_now();

  pipeline::pipeline* find_pipeline(std::string_view name) {
    for (auto& p : pipelines)
      if (p->name() == name) return p.get();
    return nullptr;
  }
  ws::hub* find_hub(std::string_view name) {
    for (auto& h : hubs)
      if (h->pipeline() == name) return h.get();
    return nullptr;
  }
};

json configured_stages(const daemon_state& d) {
  json out = json::array();
  for (const auto& p : d.pipelines) {
    const auto lock = p->lock_layout();
    for (const auto& s : p->stages())
      out.push_back({{"pipeline", p->name()},
                     {"id", s->config.id},
                     {"stage", s->config.stage},
                     {"status", pipeline::to_string(s->status)},
                     {"reason", s->reason.empty() ? json(nullptr) : json(s->reason)},
                     {"module", s->type ? json(s->type->module->origin) : json(nullptr)}});
  }
  return out;
}

void add_builtin_routes(daemon_state& d, http::route_table& routes) {
  routes.add("GET", "/api/health", false, "", [&d](const http::request_context&, http::responder respond) {
    json pipelines = json::array();
    json degraded = json::array();  // stages that run but cannot do their work, and why
    bool all_running = true;
    for (const auto& p : d.pipelines) {
      pipelines.push_back({{"name", p->name()}, {"running", p->running()}});
      all_running = all_running && p->running();
      const auto lock = p->lock_layout();
      for (const auto& slot : p->stages()) {
        if (slot->status != pipeline::stage_status::ok) continue;
        if (auto [is_degraded, reason] = slot->counters.health(); is_degraded)
          degraded.push_back(
              {{"pipeline", p->name()}, {"stage", slot->config.id}, {"reason", std::move(reason)}});
      }
    }
    const bool ok = all_running && degraded.empty();
    respond(http::json_response(beast_http::status::ok,
                                {{"status", ok ? "ok" : "degraded"},
                                 {"degraded", std::move(degraded)},
                                 {"version", MARIONETTE_VERSION},
                                 {"uptime_s", monotonic_now() - d.started},
                                 {"pipelines", std::move(pipelines)},
                                 {"auth", {{"token_required", d.cfg.server.api_token.has_value()}}}}));
  });
  routes.add("GET", "/api/plugins", false, "", [&d](const http::request_context&, http::responder respond) {
    json body = d.reg.to_json();
    body["configured"] = configured_stages(d);
    respond(http::json_response(beast_http::status::ok, body));
  });
  routes.add(
      "GET", "/api/pipeline", false, "", [&d](const http::request_context& ctx, http::responder respond) {
        const std::string name = ctx.query_param("name").value_or(d.pipelines.front()->name());
        pipeline::pipeline* p = d.find_pipeline(name);
        if (!p) return respond(http::error_response(beast_http::status::not_found, "no such pipeline", name));
        json body = p->describe();
        {
          const auto lock = p->lock_layout();
          for (auto& stage : body["stages"])
            for (const auto& slot : p->stages())
              if (slot->config.id == stage["id"]) stage["sources"] = d.editor->sources(name, *slot);
        }
        if (ws::hub* h = d.find_hub(name)) {
          const auto s = h->stats();
          body["clients"] = {{"connected", s.clients},
                             {"connected_total", s.connected_total},
                             {"frames_sent", s.frames_sent},
                             {"poses_replaced", s.poses_replaced},
                             {"poses_coalesced", s.poses_coalesced},
                             {"queue_dropped", s.queue_dropped},
                             {"stalled_closed", s.stalled_closed}};
        }
        if (auto it = d.rest_queues.find(name); it != d.rest_queues.end())
          body["rest_queue"] = {{"pending", it->second->pending()},
                                {"limit", it->second->limit()},
                                {"refused", it->second->refused()},
                                {"abandoned", it->second->abandoned_total()}};
        json names = json::array();
        for (const auto& q : d.pipelines) names.push_back(q->name());
        body["pipelines"] = std::move(names);
        respond(http::json_response(beast_http::status::ok, body));
      });
  routes.add("GET", "/api/serial-ports", false, "",
             [](const http::request_context&, http::responder respond) {
               respond(http::json_response(beast_http::status::ok, list_serial_ports()));
             });
  routes.add("GET", "/metrics", false, "", [&d](const http::request_context&, http::responder respond) {
    http::response r{beast_http::status::ok, 11};
    r.set(beast_http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
    r.set(beast_http::field::cache_control, "no-store");
    r.body() = render_metrics(d.reg, d.pipelines, d.rest_queues, d.hubs, d.server->stats(),
                              monotonic_now() - d.started);
    r.prepare_payload();
    respond(std::move(r));
  });
  // The document of this API with the running stages' routes (see daemon/served_openapi.hpp).
  routes.add("GET", "/api/openapi.yaml", false, "",
             [&d](const http::request_context&, http::responder respond) {
               http::response r{beast_http::status::ok, 11};
               r.set(beast_http::field::content_type, "application/yaml");
               r.body() = d.openapi;
               r.prepare_payload();
               respond(std::move(r));
             });
  // The stream's skeleton message of a pipeline (without a connection's topics).
  routes.add(
      "GET", "/api/skeleton", false, "", [&d](const http::request_context& ctx, http::responder respond) {
        const std::string name = ctx.query_param("pipeline").value_or(d.pipelines.front()->name());
        ws::hub* h = d.find_hub(name);
        if (!h) return respond(http::error_response(beast_http::status::not_found, "no such pipeline", name));
        http::response r{beast_http::status::ok, 11};
        r.set(beast_http::field::content_type, "application/json");
        r.body() = h->skeleton_json().dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
        r.prepare_payload();
        respond(std::move(r));
      });
}

// Why the daemon must not start as configured: bound where the network reaches it, with no token
// to keep the network out (Redis's protected mode). nullopt when it may.
std::optional<std::string> unprotected_bind(const config::daemon_config& cfg) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(cfg.server.bind, ec);
  if (ec || address.is_loopback() || cfg.server.api_token) return std::nullopt;  // a bad address fails later
  return fmt::format(
      "{}: server.bind: {} is reachable from the network, and server.api_token is not set, so anyone "
      "there could change templates and read the stream. Set server.api_token to a secret of 8 or more "
      "characters (for example the output of `head -c 16 /dev/urandom | xxd -p`), or bind to 127.0.0.1",
      cfg.file.string(), cfg.server.bind);
}

// The address to print for people: a wildcard bind is reachable as localhost.
std::string display_host(const std::string& bind) {
  if (bind == "0.0.0.0" || bind == "::") return "localhost";
  if (bind.find(':') != std::string::npos) return "[" + bind + "]";
  return bind;
}

}  // namespace

int serve(const serve_options& options) {
  // A file over the size limit (ulimit -f) is a failed write that the stage reports and rolls
  // back, not a reason for the kernel to kill the daemon.
  std::signal(SIGXFSZ, SIG_IGN);
  daemon_state d;
  try {
    d.cfg = config::load(options.config);
  } catch (const config::config_error& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "marionette: %s\n", e.what());
    return 2;
  }
  if (options.port) d.cfg.server.port = *options.port;
  if (options.bind) d.cfg.server.bind = *options.bind;
  if (options.data_dir) d.cfg.server.data_dir = *options.data_dir;
  d.cfg.plugin_dirs.insert(d.cfg.plugin_dirs.begin(), options.plugin_dirs.begin(), options.plugin_dirs.end());
  if (auto why = unprotected_bind(d.cfg)) {
    spdlog::error("{}", *why);
    std::fprintf(stderr, "marionette: %s\n", why->c_str());
    return 2;
  }

  std::error_code ec;
  std::filesystem::create_directories(d.cfg.server.data_dir, ec);
  if (ec) {
    std::fprintf(stderr, "marionette: %s: server.data_dir: cannot create %s: %s\n", d.cfg.file.c_str(),
                 d.cfg.server.data_dir.c_str(), ec.message().c_str());
    return 2;
  }

  // Runtime edits of the pipeline are kept over the file (config/overlay.hpp).
  const std::filesystem::path overlay_path = config::overlay_file(d.cfg);
  config::overlay overlay;
  try {
    overlay = config::load_overlay(overlay_path);
  } catch (const config::config_error& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "marionette: %s\n", e.what());
    return 2;
  }
  for (const std::string& entry : config::apply_overlay(overlay, overlay_path, d.cfg))
    spdlog::warn(
        "{}: the runtime edit of {} names a stage the config file no longer has; it is kept, not used",
        overlay_path.string(), entry);

  // The daemon's own modules first: their stage ids are taken only where plugin_overrides says.
  const own_files own = find_own_files();
  if (own.plugin_dir.empty())
    spdlog::warn("no module folder found beside {}; only plugin_dirs and --plugin-dir are searched",
                 std::filesystem::read_symlink("/proc/self/exe", ec).string());
  else
    d.reg.scan({own.plugin_dir}, true);
  d.reg.allow_overrides(d.cfg.plugin_overrides);
  d.reg.scan(d.cfg.plugin_dirs);
  if (d.cfg.server.web_root.empty()) d.cfg.server.web_root = own.web_root;
  if (d.cfg.server.web_root.empty())
    spdlog::warn("no viewer found beside the executable and no server.web_root set: the page is not served");
  try {
    for (auto& pc : d.cfg.pipelines) {
      auto p = std::make_unique<pipeline::pipeline>(pc, d.cfg.file, d.cfg.server.data_dir);
      p->build(d.reg);
      auto h = std::make_unique<ws::hub>(p->name(), d.cfg.server.websocket);
      if (auto [slot, ext] = p->find_extension(MARIONETTE_EXT_SKELETON); ext)
        h->set_skeleton(static_cast<const mar_skeleton_extension*>(ext)->skeleton(slot->stage));
      auto w = std::make_unique<sensor_watch>(*p, *h);
      p->set_observer(
          [hub = h.get(), watch = w.get()](const mar_message& m, const pipeline::stage_slot& source) {
            watch->on_message(m, source);
            hub->on_message(m);
          });
      p->set_second_hook([watch = w.get()] { watch->each_second(); });
      // A replaced stage that drew the avatar hands its skeleton over before it goes.
      p->set_replaced_hook([hub = h.get(), watch = w.get()](const pipeline::stage_slot& slot) {
        watch->on_replaced(slot);
        if (!slot.stage->get_extension) return;
        if (const auto* ext = static_cast<const mar_skeleton_extension*>(
                slot.stage->get_extension(slot.stage, MARIONETTE_EXT_SKELETON)))
          hub->announce_skeleton(ext->skeleton(slot.stage));
      });
      d.pipelines.push_back(std::move(p));
      d.hubs.push_back(std::move(h));
      d.watches.push_back(std::move(w));
    }
  } catch (const pipeline::startup_error& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "marionette: %s\n", e.what());
    return 2;
  }

  d.editor = std::make_unique<pipeline_editor>(d.cfg, d.reg, d.pipelines, std::move(overlay));
  for (auto& p : d.pipelines) {
    p->set_params_saver([editor = d.editor.get()](pipeline::stage_slot& slot, const json& patch) {
      return editor->save_params(slot, patch);
    });
    p->set_async_params_saver([editor = d.editor.get()](pipeline::stage_slot& slot, const json& patch,
                                                        std::function<void(pipeline::save_result)> then) {
      return editor->save_params_async(slot, patch, std::move(then));
    });
  }

  http::route_table routes;
  d.editor->add_routes(routes);
  for (auto& p : d.pipelines) {
    auto queue = std::make_shared<rest_queue>(d.cfg.server.max_queued_requests);
    d.rest_queues[p->name()] = queue;
    add_stage_routes(*p, routes, queue);
  }
  add_builtin_routes(d, routes);
  {
    std::map<std::string, sensor_watch*> watches;
    std::map<std::string, pipeline::pipeline*> by_name;
    for (size_t i = 0; i < d.pipelines.size(); ++i) {
      watches[d.pipelines[i]->name()] = d.watches[i].get();
      by_name[d.pipelines[i]->name()] = d.pipelines[i].get();
    }
    add_sensor_routes(routes, watches, by_name, d.pipelines.front()->name());
  }
  try {
    d.openapi = served_openapi_document(d.pipelines);
  } catch (const std::exception& e) {  // the built-in document parses; this is a bug, not bad input
    spdlog::error("cannot build the OpenAPI document: {}", e.what());
    d.openapi = std::string(openapi_document());
  }

  std::map<std::string, ws::hub*> hub_map;
  for (auto& h : d.hubs) hub_map[h->pipeline()] = h.get();
  d.ioc = std::make_unique<asio::io_context>(static_cast<int>(d.cfg.server.threads));
  d.server = std::make_unique<http::server>(*d.ioc, d.cfg.server, std::move(routes), std::move(hub_map));
  try {
    d.server->start();
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "marionette: %s\n", e.what());
    return 1;
  }
  try {
    for (auto& p : d.pipelines) p->start();
  } catch (const pipeline::startup_error& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "marionette: %s\n", e.what());
    for (auto& p : d.pipelines) p->stop();
    return 2;
  }

  std::promise<int> stop_signal;
  asio::signal_set signals(*d.ioc, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& e, int sig) {
    if (!e) stop_signal.set_value(sig);
  });
  for (uint32_t i = 0; i < d.cfg.server.threads; ++i)
    d.threads.emplace_back([&d] {
      for (;;) {
        try {
          d.ioc->run();
          return;
        } catch (const std::exception& e) {
          spdlog::error("network thread: {}", e.what());
        }
      }
    });

  const std::string host = display_host(d.cfg.server.bind);
  spdlog::info("serving on http://{}:{}/ with {} pipeline(s)", host, d.server->port(), d.pipelines.size());
  std::printf("marionette: serving http://%s:%u/ (viewer), ws://%s:%u/ws (poses)\n", host.c_str(),
              d.server->port(), host.c_str(), d.server->port());
  std::fflush(stdout);

  const int sig = stop_signal.get_future().get();
  spdlog::info("signal {} received, stopping", sig);
  const double t0 = monotonic_now();
  d.server->stop_accepting();
  for (auto& h : d.hubs) h->close_all();
  d.editor->stop();
  for (auto& p : d.pipelines) p->stop();
  for (auto& h : d.hubs) h->stop();  // what the pipelines emitted last is written
  // Give clients a moment to take their close frames, then stop the network threads.
  while (d.server->stats().connections > 0 && monotonic_now() - t0 < 0.5)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  d.server->shutdown();
  d.ioc->stop();
  for (auto& t : d.threads) t.join();
  signals.cancel();
  spdlog::info("stopped in {:.0f} ms", (monotonic_now() - t0) * 1000);
  return 0;
}

}  // namespace marionette::daemon
