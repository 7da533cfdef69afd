// The daemon: loads the config, the plugins and the pipelines, serves HTTP and WebSocket, and
// shuts everything down cleanly on SIGINT or SIGTERM. `marionette serve` runs one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace marionette::daemon {

struct serve_options {
  std::filesystem::path config = "config/default.json";
  std::optional<uint16_t> port;
  std::optional<std::string> bind;
  std::optional<std::filesystem::path> data_dir;
  std::vector<std::filesystem::path> plugin_dirs;  // added before the config's
};

// Runs until a signal asks it to stop. Returns the process exit status: 0 after a clean stop,
// 2 when the config, a plugin or a required stage stops start-up (the message names the file,
// the field or stage, and the reason), 1 for other start-up failures (e.g. port in use).
int serve(const serve_options& options);

}  // namespace marionette::daemon
