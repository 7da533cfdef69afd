// Relative paths in a config resolve against the config file's folder, so a config and the files it
// names can be moved or copied together. A stage marks its path params with "format": "path" in
// its schema; the host resolves them before the stage sees its params.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>

namespace marionette::config {

// `path` made absolute against `base` when it is relative (and lexically normalised); an empty
// path stays empty (it means "none" or "the default" to the stages that use it).
std::filesystem::path resolve_against(const std::filesystem::path& path, const std::filesystem::path& base);

// Resolves, in place, every non-empty string of `value` whose schema says "format": "path", under
// "properties" and "items" (a path inside "oneOf" is left as written).
void resolve_path_params(const nlohmann::json& schema, nlohmann::json& value,
                         const std::filesystem::path& base);

}  // namespace marionette::config
