#include "cli/commands.hpp"

#include <functional>
#include <iostream>
#include <vector>

namespace marionette::cli {

namespace {
struct tool {
  CLI::App* command;
  std::function<int()> run;
};
std::vector<tool>& tools() {
  static std::vector<tool> all;
  return all;
}
}  // namespace

void add_tool_commands(CLI::App& app) {
  (void)app;
  // Tool commands register here as their plugins land.
}

int run_tool_command(CLI::App&) {
  for (const auto& t : tools())
    if (t.command->parsed()) return t.run();
  std::cerr << "marionette: no command given (see --help)\n";
  return 2;
}

}  // namespace marionette::cli
