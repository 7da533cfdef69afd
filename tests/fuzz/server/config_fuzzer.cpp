// Fuzzes the config loader on a file's text: any text is either refused with a config_error whose
// message names the file (invalid JSON, JSON nested deeper than the limit, or a bad field) or
// accepted; an accepted config written back out with every field and loaded again is the same
// config, and writing that one gives the same text. The first byte, when it is '#', asks for the
// rest to be wrapped in 40 to 100 levels of arrays: the nesting limit is exercised at once.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include <marionette/json_limits.hpp>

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
    for (const auto& st : p.stages) {
      json stage = {{"id", st.id}, {"stage", st.stage}, {"params", st.params}, {"required", st.required}};
      if (st.inputs) stage["inputs"] = *st.inputs;
      stages.push_back(std::move(stage));
    }
    pipelines.push_back({{"name", p.name}, {"queue_limit", p.queue_limit}, {"stages", stages}});
  }
  json dirs = json::array();
  for (const auto& d : c.plugin_dirs) dirs.push_back(d.string());
  json out = {{"server",
               {{"bind", s.bind},
                {"port", s.port},
                {"api_token", s.api_token ? json(*s.api_token) : json(nullptr)},
                {"data_dir", s.data_dir.string()},
                {"threads", s.threads},
                {"max_connections", s.max_connections},
                {"max_body_bytes", s.max_body_bytes},
                {"max_header_bytes", s.max_header_bytes},
                {"read_timeout", s.read_timeout},
                {"keep_alive_timeout", s.keep_alive_timeout},
                {"max_requests_per_connection", s.max_requests_per_connection},
                {"max_queued_requests", s.max_queued_requests},
                {"allowed_hosts", s.allowed_hosts},
                {"allowed_origins", s.allowed_origins},
                {"websocket",
                 {{"read_message_max", s.websocket.read_message_max},
                  {"stall_timeout", s.websocket.stall_timeout},
                  {"queue_limit", s.websocket.queue_limit},
                  {"idle_timeout", s.websocket.idle_timeout},
                  {"send_buffer", s.websocket.send_buffer}}}}},
              {"plugin_dirs", dirs},
              {"plugin_overrides", c.plugin_overrides},
              {"pipelines", pipelines}};
  // No web_root: the viewer installed with the daemon.
  if (!s.web_root.empty()) out["server"]["web_root"] = s.web_root.string();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  if (!text.empty() && text[0] == '#') {
    const size_t depth = 40 + (text.size() > 1 ? static_cast<unsigned char>(text[1]) % 61 : 0);
    text = std::string(depth, '[') + text.substr(std::min<size_t>(2, text.size())) + std::string(depth, ']');
  }
  daemon_config first;
  try {
    first = parse_text(text, "fuzz.json");
  } catch (const config_error& e) {
    // "fuzz.json: <field path or line>: <reason>", or the nesting limit
    const std::string_view what = e.what();
    require(what.rfind("fuzz.json: ", 0) == 0);
    require(what.find(": ", 11) != std::string_view::npos ||
            what == "fuzz.json: JSON nested deeper than 64 levels" ||
            what.find("invalid JSON") != std::string_view::npos);
    if (marionette::sdk::json_nests_deeper_than(text, marionette::sdk::json_max_depth))
      require(what == "fuzz.json: JSON nested deeper than 64 levels");
    return 0;
  }
  require(!marionette::sdk::json_nests_deeper_than(text, marionette::sdk::json_max_depth));
  require(!first.pipelines.empty());
  const json written = written_out(first);
  daemon_config second;
  try {
    second = parse(written, "fuzz.json");  // the DOM: written out, it nests a level deeper
  } catch (const config_error&) {
    std::abort();  // what the loader accepted, written out in full, must load again
  }
  require(written_out(second) == written);
  require(second.pipelines.size() == first.pipelines.size());
  for (size_t i = 0; i < first.pipelines.size(); ++i)
    require(second.pipelines[i].stages.size() == first.pipelines[i].stages.size());
  return 0;
}
