// `marionette inspect MODULE.so [--stage ID] [--params JSON] [--json]`: what a module offers, read
// the way the daemon reads it (the registry's ABI checks, the schema rules), and, with --params,
// whether a params object would start the stage: the schema's checks and the stage's own, without
// a daemon.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <marionette/json_limits.hpp>

#include "cli/commands.hpp"
#include "config/json_schema.hpp"
#include "pipeline/pipeline.hpp"
#include "registry/registry.hpp"

namespace marionette::cli {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct inspect_options {
  std::string module;
  std::string stage;
  std::string params;
  bool as_json = false;
};

// Creates one instance (in a throw-away data folder) to learn what it serves, or why it refuses
// the params. The stage is optional so that a refusal is recorded instead of thrown.
struct trial {
  json routes = json::array();
  bool created = false;
  std::string refusal;
};

trial try_create(const registry::registry& reg, const registry::stage_type& type, const json& params) {
  config::pipeline_config pc;
  pc.name = "inspect";
  config::stage_config sc;
  sc.id = "stage";
  sc.stage = type.id;
  sc.params = params;
  sc.required = false;
  sc.path = "@";
  pc.stages.push_back(sc);
  std::error_code ec;
  const fs::path dir = fs::temp_directory_path(ec) / fmt::format("marionette-inspect-{}", ::getpid());
  trial t;
  {
    pipeline::pipeline p(pc, "", dir);
    p.build(reg);
    const auto& slot = *p.stages().front();
    t.created = slot.stage != nullptr;
    t.refusal = slot.reason;
    if (t.refusal.starts_with("@.")) t.refusal.erase(0, 2);  // "params.field: why", as --params names it
    if (slot.stage && slot.stage->get_extension)
      if (const auto* rest = static_cast<const mar_rest_extension*>(
              slot.stage->get_extension(slot.stage, MARIONETTE_EXT_REST)))
        for (uint32_t i = 0; i < rest->route_count; ++i)
          t.routes.push_back({{"method", rest->routes[i].method ? rest->routes[i].method : ""},
                              {"pattern", rest->routes[i].pattern ? rest->routes[i].pattern : ""},
                              {"mutating", rest->routes[i].mutating != 0},
                              {"consumes", rest->routes[i].consumes ? rest->routes[i].consumes : ""}});
  }
  fs::remove_all(dir, ec);
  return t;
}

// One line per param, nested objects' params under their dotted names (calibration.gyro_offset).
void print_params(std::ostream& out, const json& schema, const std::string& prefix) {
  const json required = schema.value("required", json::array());
  const json properties = schema.value("properties", json::object());  // kept: items() must not dangle
  for (const auto& [name, p] : properties.items()) {
    const std::string full = prefix + name;
    if (p.value("type", json()) == "object" && p.contains("properties")) {
      print_params(out, p, full + ".");
      continue;
    }
    std::string line = fmt::format(
        "    {:<20} {}", full,
        p.contains("type") ? p["type"].dump() : (p.contains("enum") ? "enum " + p["enum"].dump() : "any"));
    if (p.contains("default")) line += " = " + p["default"].dump();
    if (std::find(required.begin(), required.end(), name) != required.end()) line += " (required)";
    if (p.value("format", "") == "path") line += " (path, relative to the config file)";
    if (p.contains("description")) line += "  " + p["description"].get<std::string>();
    out << line << "\n";
  }
}

void print_stage(std::ostream& out, const json& s) {
  out << fmt::format("\nstage {} {} ({})\n  {}\n", s["id"].get<std::string>(),
                     s["version"].get<std::string>(), s["kind"].get<std::string>(),
                     s["description"].get<std::string>());
  if (s["status"] != "ok")
    out << fmt::format("  refused: {}: {}\n", s["status"].get<std::string>(), s["reason"].get<std::string>());
  out << fmt::format("  accepts: {}\n  emits:   {}\n",
                     s["accepts"].empty() ? "nothing" : fmt::format("{}", fmt::join(s["accepts"], ", ")),
                     s["emits"].empty() ? "nothing" : fmt::format("{}", fmt::join(s["emits"], ", ")));
  const json& props = s["params_schema"].value("properties", json::object());
  out << (props.empty() ? "  params:  none\n" : "  params:\n");
  print_params(out, s["params_schema"], "");
  if (s.contains("routes")) {
    if (s["routes"].empty())
      out << "  routes:  none\n";
    else
      out << "  routes (also under /api/pipelines/{pipeline}/stages/{id}/):\n";
    for (const auto& r : s["routes"])
      out << fmt::format("    {:<6} {}{}\n", r["method"].get<std::string>(), r["pattern"].get<std::string>(),
                         r["mutating"].get<bool>() ? "  (writes)" : "");
  } else if (s.contains("routes_unknown")) {
    out << fmt::format("  routes:  unknown without params ({})\n", s["routes_unknown"].get<std::string>());
  }
}

int run_inspect(const inspect_options& o) {
  registry::registry reg;
  const registry::module_record& m = reg.load(o.module);
  json doc = reg.to_json();
  json module = doc["modules"].front();
  json stages = json::array();
  for (const auto& s : doc["stages"]) stages.push_back(s);
  if (!o.stage.empty()) {
    json chosen = json::array();
    for (const auto& s : stages)
      if (s["id"] == o.stage) chosen.push_back(s);
    if (chosen.empty()) {
      std::cerr << fmt::format("marionette inspect: {} offers no stage \"{}\"\n", o.module, o.stage);
      return 2;
    }
    stages = chosen;
  }

  std::optional<json> params;
  if (!o.params.empty()) {
    try {
      params = sdk::parse_json(o.params);
    } catch (const std::exception& e) {
      std::cerr << fmt::format("marionette inspect: --params: invalid JSON: {}\n", e.what());
      return 2;
    }
    if (stages.size() != 1) {
      std::cerr << "marionette inspect: --params needs --stage ID: the module offers several stages\n";
      return 2;
    }
  }

  int status = m.status == registry::module_status::ok ? 0 : 1;
  json verdict;
  for (auto& s : stages) {
    const registry::stage_type* type = reg.find(s["id"].get<std::string>());
    if (!type) continue;
    json given = params.value_or(json::object());
    if (auto e = config::validate(type->schema, given, "params")) {
      s["routes_unknown"] = fmt::format("{}: {}", e->path, e->message);
      if (params) verdict = {{"valid", false}, {"error", s["routes_unknown"]}};
      continue;
    }
    const trial t = try_create(reg, *type, given);
    if (t.created) {
      s["routes"] = t.routes;
      if (params) verdict = {{"valid", true}, {"params", given}};
    } else {
      s["routes_unknown"] = t.refusal;
      if (params) verdict = {{"valid", false}, {"error", t.refusal}};
    }
  }
  if (params && verdict.value("valid", false) == false) status = 2;

  if (o.as_json) {
    json out = {{"module", module}, {"host_abi", doc["host_abi"]}, {"stages", stages}};
    if (params) out["params_check"] = verdict;
    std::cout << out.dump(2) << "\n";
    return status;
  }
  std::cout << fmt::format("module {} {}\n  file:   {}\n  ABI:    {}.{} (this host: {}.{})\n  status: {}{}\n",
                           module["name"].get<std::string>(), module["version"].get<std::string>(),
                           module["origin"].get<std::string>(), module["abi"]["major"].get<int>(),
                           module["abi"]["minor"].get<int>(), MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR,
                           module["status"].get<std::string>(),
                           module["reason"].is_string() ? ": " + module["reason"].get<std::string>() : "");
  for (const auto& s : stages) print_stage(std::cout, s);
  if (params) {
    if (verdict.value("valid", false))
      std::cout << fmt::format("\nparams valid: {}\n", verdict["params"].dump());
    else
      std::cout << fmt::format("\nparams refused: {}\n", verdict.value("error", std::string("?")));
  }
  return status;
}

}  // namespace

void add_inspect_command(CLI::App& app, tool_list& tools) {
  auto o = std::make_shared<inspect_options>();
  auto* c = app.add_subcommand("inspect", "Show a plugin module's stages, params and routes; check params");
  c->add_option("module", o->module, "The module file (.so)")->required()->check(CLI::ExistingFile);
  c->add_option("--stage", o->stage, "Only this stage id");
  c->add_option("--params", o->params,
                "A params object to check against the stage (needs --stage when the module has several)");
  c->add_flag("--json", o->as_json, "Print JSON instead of text");
  tools.push_back({c, [o] { return run_inspect(*o); }});
}

}  // namespace marionette::cli
