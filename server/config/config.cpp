#include "config/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include <marionette/json_limits.hpp>

#include "config/json_schema.hpp"
#include "config/path_params.hpp"

namespace marionette::config {

using nlohmann::json;

namespace {

const char* const schema_text = R"json({
  "type": "object",
  "additionalProperties": false,
  "properties": {
    "$schema": {"type": "string"},
    "server": {
      "type": "object", "additionalProperties": false, "default": {},
      "properties": {
        "bind": {"type": "string", "minLength": 1, "default": "127.0.0.1"},
        "port": {"type": "integer", "minimum": 0, "maximum": 65535, "default": 8080},
        "api_token": {"type": ["string", "null"], "minLength": 8, "default": null},
        "allowed_hosts": {"type": "array", "default": [],
                          "items": {"type": "string", "pattern": "^[A-Za-z0-9._-]{1,253}$"}},
        "allowed_origins": {"type": "array", "default": [],
                            "items": {"type": "string", "pattern": "^[a-z][a-z0-9+.-]*://[^/?#@ ]+/?$"}},
        "data_dir": {"type": "string", "minLength": 1, "default": "var"},
        "web_root": {"type": "string", "minLength": 1},
        "threads": {"type": "integer", "minimum": 1, "maximum": 64, "default": 2},
        "max_connections": {"type": "integer", "minimum": 1, "maximum": 100000, "default": 4096},
        "max_body_bytes": {"type": "integer", "minimum": 1024, "maximum": 1073741824, "default": 1048576},
        "max_header_bytes": {"type": "integer", "minimum": 1024, "maximum": 1048576, "default": 8192},
        "read_timeout": {"type": "number", "exclusiveMinimum": 0, "default": 15},
        "keep_alive_timeout": {"type": "number", "exclusiveMinimum": 0, "default": 60},
        "max_requests_per_connection": {"type": "integer", "minimum": 1, "default": 1000},
        "max_queued_requests": {"type": "integer", "minimum": 1, "maximum": 65536, "default": 64},
        "websocket": {
          "type": "object", "additionalProperties": false, "default": {},
          "properties": {
            "read_message_max": {"type": "integer", "minimum": 125, "maximum": 16777216, "default": 65536},
            "stall_timeout": {"type": "number", "exclusiveMinimum": 0, "default": 5},
            "queue_limit": {"type": "integer", "minimum": 1, "maximum": 65536, "default": 256},
            "idle_timeout": {"type": "number", "exclusiveMinimum": 0, "default": 30},
            "send_buffer": {"type": "integer", "minimum": 4096, "maximum": 67108864, "default": 16384}
          }
        }
      }
    },
    "plugin_dirs": {"type": "array", "items": {"type": "string", "minLength": 1}, "default": []},
    "plugin_overrides": {"type": "array", "default": [],
                         "items": {"type": "string", "pattern": "^[a-z0-9_]+(\\.[a-z0-9_]+)+$"}},
    "pipeline": {"type": "array", "items": {"$comment": "stage"}},
    "pipelines": {
      "type": "array", "minItems": 1,
      "items": {
        "type": "object", "additionalProperties": false, "required": ["name", "stages"],
        "properties": {
          "name": {"type": "string", "pattern": "^[A-Za-z0-9_.-]{1,64}$"},
          "stages": {"type": "array"},
          "queue_limit": {"type": "integer", "minimum": 1, "default": 4096}
        }
      }
    }
  }
})json";

const char* const stage_schema_text = R"json({
  "type": "object", "additionalProperties": false, "required": ["id", "stage"],
  "properties": {
    "id": {"type": "string", "pattern": "^[A-Za-z0-9_.-]{1,64}$"},
    "stage": {"type": "string", "pattern": "^[a-z0-9_]+(\\.[a-z0-9_]+)+$"},
    "params": {"type": "object", "default": {}},
    "required": {"type": "boolean", "default": true},
    "inputs": {"type": "array", "maxItems": 64, "items": {"type": "string", "pattern": "^[A-Za-z0-9_.-]{1,64}$"}}
  }
})json";

[[noreturn]] void raise(const std::filesystem::path& file, const std::string& path,
                        const std::string& message) {
  throw config_error(fmt::format("{}: {}: {}", file.string(), path, message));
}

bool only_dots(const std::string& name) { return name.find_first_not_of('.') == std::string::npos; }

// " (the stages before it: a, b)" for an error about an input that is not among them.
std::string earlier_ids(const std::vector<stage_config>& before) {
  if (before.empty()) return " (it is the first stage)";
  std::string list;
  for (const auto& s : before) list += (list.empty() ? "" : ", ") + s.id;
  return fmt::format(" (the stages before it: {})", list);
}

std::vector<stage_config> parse_stages(json& stages, const std::string& path,
                                       const std::filesystem::path& file) {
  static const json stage_schema = json::parse(stage_schema_text);
  std::vector<stage_config> out;
  std::set<std::string> ids;
  for (size_t i = 0; i < stages.size(); ++i) {
    const std::string at = fmt::format("{}[{}]", path, i);
    if (auto e = validate(stage_schema, stages[i], at)) raise(file, e->path, e->message);
    stage_config s;
    s.id = stages[i]["id"].get<std::string>();
    s.stage = stages[i]["stage"].get<std::string>();
    s.params = stages[i]["params"];
    s.required = stages[i]["required"].get<bool>();
    s.path = at;
    s.file_stage = s.stage;
    s.file_params = s.params;
    if (stages[i].contains("inputs")) {
      s.inputs.emplace();
      const json& inputs = stages[i]["inputs"];
      for (size_t k = 0; k < inputs.size(); ++k) {
        const std::string input = inputs[k].get<std::string>();
        const std::string where = fmt::format("{}.inputs[{}]", at, k);
        // Messages flow forwards only, so a stage can take input from the stages before it.
        if (!ids.contains(input))
          raise(file, where,
                input == s.id ? fmt::format("\"{}\" is this stage itself", input)
                              : fmt::format("\"{}\" is not an earlier stage of this pipeline{}", input,
                                            earlier_ids(out)));
        if (std::find(s.inputs->begin(), s.inputs->end(), input) != s.inputs->end())
          raise(file, where, fmt::format("\"{}\" is listed twice", input));
        s.inputs->push_back(input);
      }
    }
    // Ids name the stage's routes (/api/pipelines/{pipeline}/stages/{id}/...) and its data folder.
    if (only_dots(s.id)) raise(file, at + ".id", fmt::format("\"{}\" is a path segment, not a name", s.id));
    if (!ids.insert(s.id).second) raise(file, at + ".id", fmt::format("duplicate stage id \"{}\"", s.id));
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

std::filesystem::path config_folder(const std::filesystem::path& file) {
  if (file.empty()) return {};
  std::error_code ec;
  const auto absolute = std::filesystem::absolute(file, ec);
  return ec ? file.parent_path() : absolute.parent_path();
}

const json& config_schema() {
  static const json schema = json::parse(schema_text);
  return schema;
}

daemon_config parse(const json& document, const std::filesystem::path& file) {
  json doc = document;
  if (auto e = validate(config_schema(), doc)) raise(file, e->path, e->message);

  daemon_config cfg;
  cfg.file = file;
  const json& s = doc["server"];
  cfg.server.bind = s["bind"].get<std::string>();
  cfg.server.port = s["port"].get<uint16_t>();
  if (s["api_token"].is_string()) cfg.server.api_token = s["api_token"].get<std::string>();
  for (const auto& h : s["allowed_hosts"]) cfg.server.allowed_hosts.push_back(h.get<std::string>());
  for (const auto& o : s["allowed_origins"]) cfg.server.allowed_origins.push_back(o.get<std::string>());
  // Relative paths are the config file's, wherever the daemon was started from.
  const std::filesystem::path base = config_folder(file);
  cfg.server.data_dir = resolve_against(s["data_dir"].get<std::string>(), base);
  if (s.contains("web_root")) cfg.server.web_root = resolve_against(s["web_root"].get<std::string>(), base);
  cfg.server.threads = s["threads"].get<uint32_t>();
  cfg.server.max_connections = s["max_connections"].get<uint32_t>();
  cfg.server.max_body_bytes = s["max_body_bytes"].get<uint64_t>();
  cfg.server.max_header_bytes = s["max_header_bytes"].get<uint32_t>();
  cfg.server.read_timeout = s["read_timeout"].get<double>();
  cfg.server.keep_alive_timeout = s["keep_alive_timeout"].get<double>();
  cfg.server.max_requests_per_connection = s["max_requests_per_connection"].get<uint32_t>();
  cfg.server.max_queued_requests = s["max_queued_requests"].get<uint32_t>();
  const json& ws = s["websocket"];
  cfg.server.websocket.read_message_max = ws["read_message_max"].get<uint32_t>();
  cfg.server.websocket.stall_timeout = ws["stall_timeout"].get<double>();
  cfg.server.websocket.queue_limit = ws["queue_limit"].get<uint32_t>();
  cfg.server.websocket.idle_timeout = ws["idle_timeout"].get<double>();
  cfg.server.websocket.send_buffer = ws["send_buffer"].get<uint32_t>();

  for (const auto& dir : doc["plugin_dirs"])
    cfg.plugin_dirs.push_back(resolve_against(dir.get<std::string>(), base));
  for (const auto& id : doc["plugin_overrides"]) cfg.plugin_overrides.insert(id.get<std::string>());

  const bool single = doc.contains("pipeline");
  if (single && doc.contains("pipelines"))
    raise(file, "pipelines", "give either \"pipeline\" or \"pipelines\", not both");
  if (single) {
    pipeline_config p;
    p.stages = parse_stages(doc["pipeline"], "pipeline", file);
    cfg.pipelines.push_back(std::move(p));
  } else if (doc.contains("pipelines")) {
    std::set<std::string> names;
    json& list = doc["pipelines"];
    for (size_t i = 0; i < list.size(); ++i) {
      pipeline_config p;
      p.name = list[i]["name"].get<std::string>();
      p.queue_limit = list[i]["queue_limit"].get<uint32_t>();
      if (only_dots(p.name))
        raise(file, fmt::format("pipelines[{}].name", i),
              fmt::format("\"{}\" is a path segment, not a name", p.name));
      if (!names.insert(p.name).second)
        raise(file, fmt::format("pipelines[{}].name", i),
              fmt::format("duplicate pipeline name \"{}\"", p.name));
      p.stages = parse_stages(list[i]["stages"], fmt::format("pipelines[{}].stages", i), file);
      cfg.pipelines.push_back(std::move(p));
    }
  } else {
    cfg.pipelines.emplace_back();  // an empty default pipeline: the server still runs
  }
  return cfg;
}

daemon_config parse_text(std::string_view text, const std::filesystem::path& file) {
  json doc;
  try {
    doc = sdk::parse_json(text);
  } catch (const sdk::json_too_deep& e) {
    throw config_error(fmt::format("{}: {}", file.string(), e.what()));
  } catch (const json::parse_error& e) {
    // nlohmann reports a byte offset; turn it into a line number for humans.
    const size_t at = std::min<size_t>(e.byte, text.size());
    const size_t line =
        1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
    throw config_error(fmt::format("{}: line {}: invalid JSON: {}", file.string(), line, e.what()));
  } catch (const json::exception& e) {  // a number too large for a double
    throw config_error(fmt::format("{}: invalid JSON: {}", file.string(), e.what()));
  }
  return parse(doc, file);
}

daemon_config load(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw config_error(fmt::format("{}: cannot open the config file", file.string()));
  std::stringstream text;
  text << in.rdbuf();
  return parse_text(text.str(), file);
}

}  // namespace marionette::config
