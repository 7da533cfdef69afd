// Stand-alone front end of run_gesture_eval with the options of `marionette gesture-eval`, for
// measuring the recognizer from the build tree.
#include <CLI/CLI.hpp>
#include <iostream>

#include "gesture_eval.hpp"

int main(int argc, char** argv) {
  marionette::recognizer::gesture_eval_options o;
  CLI::App app{"recognizer gesture evaluation"};
  std::string group;
  app.add_option("--csv", o.csv)->required();
  app.add_option("--protocol", o.protocol);
  app.add_option("--group", group);
  app.add_option("--train", o.train);
  app.add_option("--templates", o.templates);
  app.add_flag("--closed-set", o.closed_set);
  app.add_flag("--open-set", o.open_set);
  app.add_flag("--fusion", o.fusion);
  app.add_flag("--json", o.json);
  app.add_option("--params", o.params_json);
  CLI11_PARSE(app, argc, argv);
  for (std::size_t start = 0; !group.empty() && start <= group.size();) {
    const auto comma = group.find(',', start);
    o.group.push_back(group.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return marionette::recognizer::run_gesture_eval(o, std::cout, std::cerr);
}
