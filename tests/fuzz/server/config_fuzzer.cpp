// Fuzzes the config loader: any text is either refused (invalid JSON, or a config_error whose
// message names the file and then the field) or accepted; an accepted config written back out
// with every field and loaded again is the same config, and writing that one gives the same text.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string_view>

#include "config/config.hpp"

using namespace marionette::config;
using nlohmann::json;

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

// Every field the config holds, in the file's own form (the "pipelines" list).
json written_out(const daemon_config& c) {
  const auto& s = c.server;
  json pipelines = json::array();
  for (const auto& p : c.pipelines) {
    json stages = json::array();
    for (const auto& st : p.stages)
      stages.push_back(
          {{"id", st.id}, {"stage", st.stage}, {"params", st.params}, {"required", st.required}});
    pipelines.push_back({{"name", p.name}, {"queue_limit", p.queue_limit}, {"stages", stages}});
  }
  json dirs = json::array();
  for (const auto& d : c.plugin_dirs) dirs.push_back(d.string());
  return {{"server",
           {{"bind", s.bind},
            {"port", s.port},
            {"api_token", s.api_token ? json(*s.api_token) : json(nullptr)},
            {"data_dir", s.data_dir.string()},
            {"web_root", s.web_root.string()},
            {"threads", s.threads},
            {"max_connections", s.max_connections},
            {"max_body_bytes", s.max_body_bytes},
            {"max_header_bytes", s.max_header_bytes},
            {"read_timeout", s.read_timeout},
            {"keep_alive_timeout", s.keep_alive_timeout},
            {"max_requests_per_connection", s.max_requests_per_connection},
            {"websocket",
             {{"read_message_max", s.websocket.read_message_max},
              {"stall_timeout", s.websocket.stall_timeout},
              {"queue_limit", s.websocket.queue_limit},
              {"idle_timeout", s.websocket.idle_timeout},
              {"send_buffer", s.websocket.send_buffer}}}}},
          {"plugin_dirs", dirs},
          {"pipelines", pipelines}};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const json doc = json::parse(std::string_view(reinterpret_cast<const char*>(data), size), nullptr, false);
  if (doc.is_discarded()) return 0;
  daemon_config first;
  try {
    first = parse(doc, "fuzz.json");
  } catch (const config_error& e) {
    // "fuzz.json: <field path>: <reason>"
    const std::string_view what = e.what();
    require(what.rfind("fuzz.json: ", 0) == 0);
    require(what.find(": ", 11) != std::string_view::npos);
    return 0;
  }
  require(!first.pipelines.empty());
  const json text = written_out(first);
  daemon_config second;
  try {
    second = parse(text, "fuzz.json");
  } catch (const config_error&) {
    std::abort();  // what the loader accepted, written out in full, must load again
  }
  require(written_out(second) == text);
  require(second.pipelines.size() == first.pipelines.size());
  for (size_t i = 0; i < first.pipelines.size(); ++i)
    require(second.pipelines[i].stages.size() == first.pipelines[i].stages.size());
  return 0;
}
