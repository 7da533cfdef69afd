// The daemon's configuration (DESIGN.md section 5): loaded from a JSON file, checked against the
// config schema (unknown fields and bad values are errors naming the file and the field), with
// defaults filled in. A plain value type; copy freely.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::config {

// Raised for any problem with the configuration; what() names the file and the field.
class config_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct websocket_settings {
  uint32_t read_message_max = 64 * 1024;  // bytes; control messages are small
  double stall_timeout = 5.0;             // s a write may stay blocked before the client is closed
  uint32_t queue_limit = 256;             // non-pose messages (gestures) kept per slow client
  double idle_timeout = 30.0;             // s without traffic before a ping; no pong closes
  // Kernel send buffer per client, bytes: bounds the memory a stalled client holds, how soon it
  // counts as stalled, and how many old poses can queue ahead of the newest (16 kB: about 16 JSON
  // poses; a larger buffer let 1,000 clients fall seconds behind, docs/benchmarks.md).
  uint32_t send_buffer = 16 * 1024;
};

struct server_settings {
  std::string bind = "127.0.0.1";
  uint16_t port = 8080;
  std::optional<std::string> api_token;      // mutating requests and /ws need it ("Authorization: Bearer")
  std::vector<std::string> allowed_hosts;    // Host names accepted besides IP addresses and localhost
  std::vector<std::string> allowed_origins;  // Origins accepted besides loopback ones and the daemon's own
  std::filesystem::path data_dir = "var";    // relative paths in the file are the file's folder's
  std::filesystem::path web_root;            // empty: the viewer installed with the daemon
  uint32_t threads = 2;                      // network I/O threads
  uint32_t max_connections = 4096;           // HTTP and WebSocket together
  uint64_t max_body_bytes = 1024 * 1024;     // request body limit (413 beyond)
  uint32_t max_header_bytes = 8 * 1024;      // request header limit (431 beyond)
  double read_timeout = 15.0;                // s to receive a whole request (slow clients closed)
  double keep_alive_timeout = 60.0;          // s an idle keep-alive connection is kept
  uint32_t max_requests_per_connection = 1000;
  uint32_t max_queued_requests = 64;  // REST requests waiting for a pipeline's thread (503 beyond)
  websocket_settings websocket;
};

struct stage_config {
  std::string id;         // unique within its pipeline, e.g. "sensor"
  std::string stage;      // stage type, e.g. "sensor.tcp"
  nlohmann::json params;  // as written in the file (validated later against the stage schema)
  bool required = true;   // a failing required stage stops start-up
  // The earlier stages whose messages this one receives; nullopt = every earlier stage.
  std::optional<std::vector<std::string>> inputs;
  std::string path;  // where it sits in the file, e.g. "pipeline[1]"
  // The file's own stage type and params; they differ from stage/params when the runtime overlay
  // (config/overlay.hpp) edited the stage.
  std::string file_stage;
  nlohmann::json file_params;
  std::string edited_in;  // the overlay file the edit comes from; "" when the stage is as in the file
};

struct pipeline_config {
  std::string name = "default";
  std::vector<stage_config> stages;
  uint32_t queue_limit = 4096;  // messages from source threads waiting for the pipeline thread
};

struct daemon_config {
  std::filesystem::path file;  // where it was read from ("" when built in memory)
  server_settings server;
  std::vector<std::filesystem::path> plugin_dirs;  // searched after the daemon's own module folder
  std::set<std::string> plugin_overrides;          // shipped stage ids that those modules may replace
  std::vector<pipeline_config> pipelines;
};

// The folder relative paths of `file` resolve against (absolute); empty for an in-memory config.
std::filesystem::path config_folder(const std::filesystem::path& file);

// The JSON Schema of the config file (also served for documentation).
const nlohmann::json& config_schema();

// Parses and validates a config document. `file` is used in error messages only.
daemon_config parse(const nlohmann::json& document, const std::filesystem::path& file);

// Parses a config file's text, nested at most sdk::json_max_depth deep. Throws config_error
// naming `file` (and the line for bad JSON).
daemon_config parse_text(std::string_view text, const std::filesystem::path& file);

// Reads `file` and parses it with parse_text().
daemon_config load(const std::filesystem::path& file);

}  // namespace marionette::config
