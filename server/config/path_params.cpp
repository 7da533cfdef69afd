#include "config/path_params.hpp"

namespace marionette::config {

using nlohmann::json;

std::filesystem::path resolve_against(const std::filesystem::path& path, const std::filesystem::path& base) {
  if (path.empty() || path.is_absolute() || base.empty()) return path;
  return (base / path).lexically_normal();
}

void resolve_path_params(const json& schema, json& value, const std::filesystem::path& base) {
  if (!schema.is_object()) return;
  if (value.is_string() && schema.value("format", "") == "path") {
    value = resolve_against(value.get<std::string>(), base).string();
    return;
  }
  if (value.is_object())
    if (auto props = schema.find("properties"); props != schema.end() && props->is_object())
      for (auto& [name, sub] : props->items())
        if (auto it = value.find(name); it != value.end()) resolve_path_params(sub, *it, base);
  if (value.is_array())
    if (auto items = schema.find("items"); items != schema.end())
      for (auto& element : value) resolve_path_params(*items, element, base);
}

}  // namespace marionette::config
