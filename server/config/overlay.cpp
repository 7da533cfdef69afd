#include "config/overlay.hpp"

#include <fmt/format.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>
#include <sstream>

namespace marionette::config {

using nlohmann::json;

namespace {

constexpr const char* overlay_format = "marionette.overlay/1";

[[noreturn]] void refuse_overlay(const std::filesystem::path& file, const std::string& field,
                                 const std::string& why) {
  throw config_error(fmt::format("{}: {}: {} (fix or remove the file to start from the config alone)",
                                 file.string(), field, why));
}

}  // namespace

const stage_edit* overlay::find(const std::string& pipeline, const std::string& id) const {
  const auto p = pipelines.find(pipeline);
  if (p == pipelines.end()) return nullptr;
  const auto s = p->second.find(id);
  return s == p->second.end() ? nullptr : &s->second;
}

bool overlay::empty() const {
  for (const auto& [name, stages] : pipelines)
    if (!stages.empty()) return false;
  return true;
}

json overlay::to_json() const {
  json out{{"format", overlay_format}, {"pipelines", json::object()}};
  for (const auto& [name, stages] : pipelines) {
    if (stages.empty()) continue;
    json& p = out["pipelines"][name];
    for (const auto& [id, edit] : stages)
      p[id] = {{"stage", edit.stage}, {"params", edit.params}, {"changed", edit.changed}};
  }
  return out;
}

std::filesystem::path overlay_file(const daemon_config& cfg) { return cfg.server.data_dir / "overlay.json"; }

overlay load_overlay(const std::filesystem::path& file) {
  overlay out;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) return out;
    refuse_overlay(file, "(file)", "cannot be read");
  }
  std::stringstream text;
  text << in.rdbuf();
  json doc;
  try {
    doc = sdk::parse_json(text.str());
  } catch (const std::exception& e) {
    refuse_overlay(file, "(file)", fmt::format("not JSON: {}", e.what()));
  }
  if (!doc.is_object()) refuse_overlay(file, "(file)", "must be an object");
  if (doc.value("format", std::string()) != overlay_format)
    refuse_overlay(file, "format", fmt::format("must be \"{}\"", overlay_format));
  if (!doc.contains("pipelines") || !doc["pipelines"].is_object())
    refuse_overlay(file, "pipelines", "must be an object");
  for (const auto& [name, stages] : doc["pipelines"].items()) {
    const std::string at = "pipelines." + name;
    if (!stages.is_object()) refuse_overlay(file, at, "must be an object of stage ids");
    for (const auto& [id, edit] : stages.items()) {
      const std::string here = at + "." + id;
      if (!edit.is_object()) refuse_overlay(file, here, "must be an object");
      if (!edit.contains("stage") || !edit["stage"].is_string() || edit["stage"].get<std::string>().empty())
        refuse_overlay(file, here + ".stage", "must be a stage type such as \"sensor.tcp\"");
      if (!edit.contains("params") || !edit["params"].is_object())
        refuse_overlay(file, here + ".params", "must be an object");
      out.pipelines[name][id] = {edit["stage"].get<std::string>(), edit["params"],
                                 edit.value("changed", std::string())};
    }
  }
  return out;
}

void save_overlay(const std::filesystem::path& file, const overlay& o) {
  sdk::write_file_atomically(file, o.to_json().dump(2) + "\n");
}

std::vector<std::string> apply_overlay(const overlay& o, const std::filesystem::path& file,
                                       daemon_config& cfg) {
  std::vector<std::string> unused;
  for (const auto& [name, stages] : o.pipelines)
    for (const auto& [id, edit] : stages) {
      stage_config* found = nullptr;
      for (auto& p : cfg.pipelines)
        if (p.name == name)
          for (auto& s : p.stages)
            if (s.id == id) found = &s;
      if (!found) {
        unused.push_back(name + "/" + id);
        continue;
      }
      found->stage = edit.stage;
      found->params = edit.params;
      found->edited_in = file.string();
    }
  return unused;
}

std::string utc_now() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}Z", utc.tm_year + 1900, utc.tm_mon + 1, utc.tm_mday,
                     utc.tm_hour, utc.tm_min, utc.tm_sec);
}

}  // namespace marionette::config
