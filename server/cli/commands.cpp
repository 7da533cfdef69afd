#include "cli/commands.hpp"

#include <iostream>

namespace marionette::cli {

void add_tool_commands(CLI::App& app, tool_list& tools) {
  add_inspect_command(app, tools);
#ifdef MARIONETTE_HAVE_FUSION
  add_fusion_tools(app, tools);
#endif
#ifdef MARIONETTE_HAVE_RECOGNIZER
  add_recognizer_tools(app, tools);
#endif
#ifdef MARIONETTE_HAVE_SYNTHESIZER
  add_synthesizer_tools(app, tools);
#endif
#ifdef MARIONETTE_HAVE_SENSOR
  add_sensor_tools(app, tools);
#endif
  (void)app;
  (void)tools;
}

int run_tool_command(const tool_list& tools) {
  for (const auto& t : tools)
    if (t.command->parsed()) return t.run();
  std::cerr << "marionette: no command given (see --help)\n";
  return 2;
}

}  // namespace marionette::cli
