// The tool subcommands (fusion-eval, gesture-eval, synth-eval, simulate): each parses its flags
// here and calls the plugin core that implements it, so the tools run the same code as the
// daemon's stages. A command is built in when its plugin is part of the build.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace marionette::cli {

struct tool_command {
  CLI::App* command;
  std::function<int()> run;
};
using tool_list = std::vector<tool_command>;

void add_tool_commands(CLI::App& app, tool_list& tools);
// Runs whichever tool subcommand was parsed; returns its exit status.
int run_tool_command(const tool_list& tools);

// `marionette inspect`, cli/inspect.cpp.
void add_inspect_command(CLI::App& app, tool_list& tools);

// One per plugin, defined in cli/<plugin>_tools.cpp.
void add_fusion_tools(CLI::App& app, tool_list& tools);
void add_recognizer_tools(CLI::App& app, tool_list& tools);
void add_synthesizer_tools(CLI::App& app, tool_list& tools);
void add_sensor_tools(CLI::App& app, tool_list& tools);

}  // namespace marionette::cli
