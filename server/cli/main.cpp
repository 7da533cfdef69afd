// `marionette`: the daemon and its companion tools (DESIGN.md section 4).
#include <signal.h>
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <iostream>

#include "cli/commands.hpp"
#include "daemon/daemon.hpp"

int main(int argc, char** argv) {
  // A peer that goes away must cost an error code, never the process (sockets, pipes, stdout).
  ::signal(SIGPIPE, SIG_IGN);
  // Logs go to stderr; stdout carries only what a command prints as its result (e.g. the URL).
  spdlog::set_default_logger(spdlog::stderr_color_mt("marionette"));
  spdlog::cfg::load_env_levels();  // SPDLOG_LEVEL=debug for more
  CLI::App app{"Marionette: drive a 3D avatar with one inertial hand sensor", "marionette"};
  app.set_version_flag("--version", MARIONETTE_VERSION);
  app.require_subcommand(1);

  marionette::daemon::serve_options serve;
  std::string data_dir, bind;
  int port = -1;
  std::vector<std::string> plugin_dirs;
  auto* cmd = app.add_subcommand("serve", "Run the daemon");
  cmd->add_option("--config", serve.config, "Config file")->capture_default_str();
  cmd->add_option("--port", port, "HTTP port (0 = any free port)")->check(CLI::Range(0, 65535));
  cmd->add_option("--bind", bind, "Address to listen on");
  cmd->add_option("--data-dir", data_dir, "Where templates, mappings and clips are kept");
  cmd->add_option("--plugin-dir", plugin_dirs, "Extra plugin directory (searched before the config's)");

  marionette::cli::tool_list tools;
  marionette::cli::add_tool_commands(app, tools);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 uses 0 for --help/--version; bad usage is exit status 2 like other bad input.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (cmd->parsed()) {
    if (port >= 0) serve.port = static_cast<uint16_t>(port);
    if (!bind.empty()) serve.bind = bind;
    if (!data_dir.empty()) serve.data_dir = data_dir;
    for (const auto& d : plugin_dirs) serve.plugin_dirs.emplace_back(d);
    return marionette::daemon::serve(serve);
  }
  return marionette::cli::run_tool_command(tools);
}
