// The tool subcommands (fusion-eval, gesture-eval, synth-eval, simulate): each parses its flags
// here and calls the plugin core that implements it, so the tools run the same code as the
// daemon's stages. A command appears only in builds that contain its plugin.
#pragma once

#include <CLI/CLI.hpp>

namespace marionette::cli {

void add_tool_commands(CLI::App& app);
// Runs whichever tool subcommand was parsed; returns its exit status.
int run_tool_command(CLI::App& app);

}  // namespace marionette::cli
