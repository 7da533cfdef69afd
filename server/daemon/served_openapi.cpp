#include "daemon/served_openapi.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <set>

#include "daemon/openapi_document.hpp"
#include "daemon/rest_bridge.hpp"

namespace marionette::daemon {

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// The {name} segments of a pattern.
std::vector<std::string> path_parameters(const std::string& pattern) {
  std::vector<std::string> names;
  for (size_t open = pattern.find('{'); open != std::string::npos; open = pattern.find('{', open + 1))
    if (const size_t close = pattern.find('}', open); close != std::string::npos)
      names.push_back(pattern.substr(open + 1, close - open - 1));
  return names;
}

bool declares_parameter(const YAML::Node& parameters, const std::string& name) {
  if (!parameters || !parameters.IsSequence()) return false;
  for (const auto& p : parameters)
    if (p["$ref"] || (p["name"] && p["name"].as<std::string>() == name)) return true;
  return false;
}

// What a module says of its route, or the daemon's own document for a shipped stage's, or a
// generated entry that at least lists it.
YAML::Node describe_route(const YAML::Node& fragment, const YAML::Node& own_paths,
                          const mar_rest_route& route, const pipeline::stage_slot& slot) {
  const std::string method = lower(route.method);
  for (const YAML::Node& source : {fragment, own_paths}) {
    if (!source.IsMap() || !source[route.pattern] || !source[route.pattern][method]) continue;
    YAML::Node op = YAML::Clone(source[route.pattern][method]);
    // Path-level parameters move into the operation: it is copied without its path item.
    if (const YAML::Node shared = source[route.pattern]["parameters"]; shared && shared.IsSequence())
      for (const auto& p : shared) op["parameters"].push_back(YAML::Clone(p));
    return op;
  }
  YAML::Node op;
  op["tags"].push_back(slot.config.stage);
  op["summary"] = fmt::format("{} {} of {} (its module does not describe it)", route.method, route.pattern,
                              slot.config.stage);
  if (route.consumes && *route.consumes) {
    op["requestBody"]["required"] = true;
    op["requestBody"]["content"][route.consumes]["schema"] = YAML::Node(YAML::NodeType::Map);
  }
  op["responses"]["default"]["description"] = "the stage's answer; errors are {\"error\", \"detail\"}";
  return op;
}

void declare_path_parameters(YAML::Node& op, const std::string& pattern) {
  for (const std::string& name : path_parameters(pattern)) {
    if (declares_parameter(op["parameters"], name)) continue;
    YAML::Node p;
    p["name"] = name;
    p["in"] = "path";
    p["required"] = true;
    p["schema"]["type"] = "string";
    op["parameters"].push_back(p);
  }
}

// yaml-cpp forgets how a scalar was written; a quoted one ("200", "true") must stay a string.
void emit(YAML::Emitter& out, const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map:
      out << YAML::BeginMap;
      for (const auto& kv : node) {
        out << YAML::Key;
        emit(out, kv.first);
        out << YAML::Value;
        emit(out, kv.second);
      }
      out << YAML::EndMap;
      return;
    case YAML::NodeType::Sequence:
      out << YAML::BeginSeq;
      for (const auto& item : node) emit(out, item);
      out << YAML::EndSeq;
      return;
    case YAML::NodeType::Scalar: {
      const std::string& text = node.Scalar();
      if (node.Tag() != "!") {
        out << text;
      } else if (text.find('\n') != std::string::npos) {
        out << YAML::Literal << text;
      } else {
        out << YAML::DoubleQuoted << text;
      }
      return;
    }
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      out << YAML::Null;
      return;
  }
}

}  // namespace

std::string served_openapi_document(const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines) {
  YAML::Node doc = YAML::Load(std::string(openapi_document()));
  YAML::Node paths = doc["paths"];
  const YAML::Node own_paths = YAML::Clone(paths);
  std::set<std::string> tags;
  for (const auto& t : doc["tags"]) tags.insert(t["name"].as<std::string>());
  std::set<std::pair<std::string, std::string>>
      short_taken;  // (method, pattern), as the router gives them out
  for (const auto& p : pipelines)
    for (const auto& owned : p->stages()) {
      const pipeline::stage_slot& slot = *owned;
      if (!slot.stage || !slot.stage->get_extension) continue;
      const auto* rest =
          static_cast<const mar_rest_extension*>(slot.stage->get_extension(slot.stage, MARIONETTE_EXT_REST));
      if (!rest) continue;
      YAML::Node fragment;
      if (const auto* ext = static_cast<const mar_openapi_extension*>(
              slot.stage->get_extension(slot.stage, MARIONETTE_EXT_OPENAPI));
          ext && ext->paths)
        try {
          fragment = YAML::Load(ext->paths(slot.stage));  // JSON is YAML
        } catch (const YAML::Exception& e) {
          spdlog::warn("[{}/{}] its OpenAPI description is not JSON ({}); its routes get generated entries",
                       p->name(), slot.config.id, e.what());
        }
      if (!tags.contains(slot.config.stage)) {
        YAML::Node tag;
        tag["name"] = slot.config.stage;
        tag["description"] = fmt::format("served by {} ({})", slot.config.stage, slot.type->module->origin);
        doc["tags"].push_back(tag);
        tags.insert(slot.config.stage);
      }
      for (uint32_t i = 0; i < rest->route_count; ++i) {
        const mar_rest_route& route = rest->routes[i];
        if (!route.method || !route.pattern) continue;
        const auto prefixed = instance_pattern(p->name(), slot.config.id, route.pattern);
        if (!prefixed) continue;
        const std::string method = lower(route.method);
        YAML::Node op = describe_route(fragment, own_paths, route, slot);
        declare_path_parameters(op, route.pattern);
        if (short_taken.insert({method, route.pattern}).second && !own_paths[route.pattern])
          paths[route.pattern][method] = YAML::Clone(op);
        // operationIds are unique in a document: the instance's copy carries its name.
        if (op["operationId"])
          op["operationId"] =
              fmt::format("{}.{}.{}", op["operationId"].as<std::string>(), p->name(), slot.config.id);
        paths[*prefixed][method] = op;
      }
    }
  YAML::Emitter out;
  emit(out, doc);
  return std::string(out.c_str()) + "\n";
}

}  // namespace marionette::daemon
