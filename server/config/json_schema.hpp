// A validator for the subset of JSON Schema that stage parameters and the daemon's own config
// use (docs/plugins.md lists the keywords). It checks a value against a schema, fills in the
// `default` of every absent property, and reports the first problem with the path of the field.
// Stateless and thread-safe.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace marionette::config {

struct schema_error {
  std::string path;     // e.g. "pipeline[1].params.kp"
  std::string message;  // e.g. "expected number, got string"
};

// Validates `value` against `schema`, filling defaults into `value` in place. `path` is the
// path of `value` itself, prefixed to every reported field. Returns the first error, if any.
std::optional<schema_error> validate(const nlohmann::json& schema, nlohmann::json& value,
                                     const std::string& path = "");

// Checks that `schema` uses only the supported keywords and well-formed values; returns the
// first problem (path inside the schema) or nothing.
std::optional<schema_error> check_schema(const nlohmann::json& schema, const std::string& path = "");

// "string", "number", ... as JSON Schema names the type of a value ("integer" for integers).
std::string type_name(const nlohmann::json& value);

}  // namespace marionette::config
