#include "config/json_schema.hpp"

#include <fmt/format.h>
#include <marionette/json_limits.hpp>

#include <cmath>
#include <regex>
#include <set>

namespace marionette::config {

using nlohmann::json;

namespace {

const std::set<std::string>& known_keywords() {
  static const std::set<std::string> keys{"type",
                                          "properties",
                                          "required",
                                          "additionalProperties",
                                          "default",
                                          "enum",
                                          "const",
                                          "minimum",
                                          "maximum",
                                          "exclusiveMinimum",
                                          "exclusiveMaximum",
                                          "minLength",
                                          "maxLength",
                                          "pattern",
                                          "items",
                                          "minItems",
                                          "maxItems",
                                          "oneOf",
                                          "description",
                                          "title",
                                          "examples",
                                          "format",
                                          "$schema",
                                          "$comment"};
  return keys;
}

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string index(const std::string& path, size_t i) { return fmt::format("{}[{}]", path, i); }

bool matches_type(const json& value, const std::string& type) {
  if (type == "object") return value.is_object();
  if (type == "array") return value.is_array();
  if (type == "string") return value.is_string();
  if (type == "boolean") return value.is_boolean();
  if (type == "null") return value.is_null();
  if (type == "number") return value.is_number();
  if (type == "integer") {
    if (value.is_number_integer()) return true;
    if (value.is_number_float()) {
      const double d = value.get<double>();
      return std::isfinite(d) && std::floor(d) == d;
    }
  }
  return false;
}

std::string expected_types(const json& type) {
  if (type.is_string()) return type.get<std::string>();
  std::string out;
  for (size_t i = 0; i < type.size(); ++i) {
    if (i) out += i + 1 == type.size() ? " or " : ", ";
    out += type[i].get<std::string>();
  }
  return out;
}

std::optional<schema_error> fail(const std::string& path, std::string message) {
  return schema_error{path.empty() ? "(root)" : path, std::move(message)};
}

std::optional<schema_error> validate_number(const json& schema, const json& value, const std::string& path) {
  const double v = value.get<double>();
  if (auto it = schema.find("minimum"); it != schema.end() && v < it->get<double>())
    return fail(path, fmt::format("must be >= {}, got {}", it->dump(), sdk::describe_json(value)));
  if (auto it = schema.find("maximum"); it != schema.end() && v > it->get<double>())
    return fail(path, fmt::format("must be <= {}, got {}", it->dump(), sdk::describe_json(value)));
  if (auto it = schema.find("exclusiveMinimum"); it != schema.end() && v <= it->get<double>())
    return fail(path, fmt::format("must be > {}, got {}", it->dump(), sdk::describe_json(value)));
  if (auto it = schema.find("exclusiveMaximum"); it != schema.end() && v >= it->get<double>())
    return fail(path, fmt::format("must be < {}, got {}", it->dump(), sdk::describe_json(value)));
  return std::nullopt;
}

std::optional<schema_error> validate_string(const json& schema, const json& value, const std::string& path) {
  const auto& s = value.get_ref<const std::string&>();
  if (auto it = schema.find("minLength"); it != schema.end() && s.size() < it->get<size_t>())
    return fail(path, fmt::format("must be at least {} characters long", it->get<size_t>()));
  if (auto it = schema.find("maxLength"); it != schema.end() && s.size() > it->get<size_t>())
    return fail(path, fmt::format("must be at most {} characters long", it->get<size_t>()));
  if (auto it = schema.find("pattern"); it != schema.end()) {
    const std::regex re(it->get<std::string>(), std::regex::ECMAScript);
    if (!std::regex_search(s, re))
      return fail(path,
                  fmt::format("{} does not match the pattern {}", sdk::describe_json(value), it->dump()));
  }
  return std::nullopt;
}

std::optional<schema_error> validate_object(const json& schema, json& value, const std::string& path) {
  const json empty = json::object();
  const json& properties = schema.contains("properties") ? schema["properties"] : empty;
  if (auto it = schema.find("required"); it != schema.end()) {
    for (const auto& name : *it)
      if (!value.contains(name.get<std::string>()))
        return fail(child(path, name.get<std::string>()), "is required");
  }
  for (auto& [key, item] : value.items()) {
    if (auto p = properties.find(key); p != properties.end()) {
      if (auto e = validate(*p, item, child(path, key))) return e;
      continue;
    }
    auto extra = schema.find("additionalProperties");
    if (extra == schema.end() || (extra->is_boolean() && extra->get<bool>())) continue;
    if (extra->is_boolean()) return fail(child(path, key), "unknown field");
    if (auto e = validate(*extra, item, child(path, key))) return e;
  }
  for (const auto& [key, property] : properties.items()) {
    if (value.contains(key) || !property.contains("default")) continue;
    value[key] = property["default"];
    // A default object may itself have defaulted members.
    if (auto e = validate(property, value[key], child(path, key))) return e;
  }
  return std::nullopt;
}

std::optional<schema_error> validate_array(const json& schema, json& value, const std::string& path) {
  if (auto it = schema.find("minItems"); it != schema.end() && value.size() < it->get<size_t>())
    return fail(path, fmt::format("must have at least {} items, got {}", it->get<size_t>(), value.size()));
  if (auto it = schema.find("maxItems"); it != schema.end() && value.size() > it->get<size_t>())
    return fail(path, fmt::format("must have at most {} items, got {}", it->get<size_t>(), value.size()));
  if (auto it = schema.find("items"); it != schema.end()) {
    for (size_t i = 0; i < value.size(); ++i)
      if (auto e = validate(*it, value[i], index(path, i))) return e;
  }
  return std::nullopt;
}

}  // namespace

std::string type_name(const json& value) {
  switch (value.type()) {
    case json::value_t::object:
      return "object";
    case json::value_t::array:
      return "array";
    case json::value_t::string:
      return "string";
    case json::value_t::boolean:
      return "boolean";
    case json::value_t::null:
      return "null";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "integer";
    case json::value_t::number_float:
      return "number";
    default:
      return "unknown";
  }
}

std::optional<schema_error> validate(const json& schema, json& value, const std::string& path) {
  if (!schema.is_object()) return std::nullopt;  // `true` or `{}`-like: anything goes

  if (auto it = schema.find("oneOf"); it != schema.end()) {
    std::optional<schema_error> first;
    int matched = 0;
    json accepted;
    for (const auto& option : *it) {
      json copy = value;
      auto e = validate(option, copy, path);
      if (!e) {
        if (++matched == 1) accepted = std::move(copy);
      } else if (!first) {
        first = e;
      }
    }
    if (matched == 0) {
      if (it->size() == 1) return first;
      return fail(path, fmt::format("matches none of the {} allowed forms (first: {})", it->size(),
                                    first ? first->message : "?"));
    }
    if (matched > 1) return fail(path, "matches more than one of the allowed forms");
    value = std::move(accepted);
  }

  if (auto it = schema.find("type"); it != schema.end()) {
    bool ok = false;
    if (it->is_string()) {
      ok = matches_type(value, it->get<std::string>());
    } else {
      for (const auto& t : *it) ok = ok || matches_type(value, t.get<std::string>());
    }
    if (!ok) return fail(path, fmt::format("expected {}, got {}", expected_types(*it), type_name(value)));
  }
  if (auto it = schema.find("const"); it != schema.end() && value != *it)
    return fail(path, fmt::format("must be {}, got {}", it->dump(), sdk::describe_json(value)));
  if (auto it = schema.find("enum"); it != schema.end()) {
    bool found = false;
    for (const auto& allowed : *it) found = found || allowed == value;
    if (!found) {
      std::string list;
      for (const auto& allowed : *it) list += (list.empty() ? "" : ", ") + allowed.dump();
      return fail(path, fmt::format("must be one of {}, got {}", list, sdk::describe_json(value)));
    }
  }
  if (value.is_number()) return validate_number(schema, value, path);
  if (value.is_string()) return validate_string(schema, value, path);
  if (value.is_object()) return validate_object(schema, value, path);
  if (value.is_array()) return validate_array(schema, value, path);
  return std::nullopt;
}

std::optional<schema_error> check_schema(const json& schema, const std::string& path) {
  if (schema.is_boolean()) return std::nullopt;
  if (!schema.is_object()) return fail(path, "a schema must be an object");
  for (const auto& [key, item] : schema.items()) {
    if (!known_keywords().count(key)) return fail(child(path, key), "unsupported schema keyword");
    if (key == "properties") {
      if (!item.is_object()) return fail(child(path, key), "must be an object");
      for (const auto& [name, sub] : item.items())
        if (auto e = check_schema(sub, child(child(path, key), name))) return e;
    } else if (key == "items" || (key == "additionalProperties" && !item.is_boolean())) {
      if (auto e = check_schema(item, child(path, key))) return e;
    } else if (key == "oneOf") {
      if (!item.is_array() || item.empty()) return fail(child(path, key), "must be a non-empty array");
      for (size_t i = 0; i < item.size(); ++i)
        if (auto e = check_schema(item[i], index(child(path, key), i))) return e;
    } else if (key == "format") {
      if (!item.is_string()) return fail(child(path, key), "must be a string");
    } else if (key == "required" || key == "enum") {
      if (!item.is_array()) return fail(child(path, key), "must be an array");
    } else if (key == "pattern") {
      try {
        std::regex re(item.get<std::string>(), std::regex::ECMAScript);
      } catch (const std::exception&) {
        return fail(child(path, key), "is not a valid regular expression");
      }
    } else if (key == "type") {
      static const std::set<std::string> types{"object",  "array",   "string", "number",
                                               "integer", "boolean", "null"};
      const json list = item.is_array() ? item : json::array({item});
      for (const auto& t : list)
        if (!t.is_string() || !types.count(t.get<std::string>()))
          return fail(child(path, key), fmt::format("unknown type {}", t.dump()));
    }
  }
  return std::nullopt;
}

}  // namespace marionette::config
