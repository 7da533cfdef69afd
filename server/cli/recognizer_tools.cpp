#include <iostream>

#include "cli/commands.hpp"
#include "gesture_eval.hpp"

namespace marionette::cli {

void add_recognizer_tools(CLI::App& app, tool_list& tools) {
  auto options = std::make_shared<recognizer::gesture_eval_options>();
  auto group = std::make_shared<std::string>();
  auto* c = app.add_subcommand("gesture-eval", "Train templates and classify a labelled gesture CSV");
  c->add_option("--csv", options->csv, "Labelled gestures (DESIGN.md 7.3)")->required();
  c->add_option("--protocol", options->protocol, "split, within or leave-one-out")
      ->check(CLI::IsMember({"split", "within", "leave-one-out"}))
      ->capture_default_str();
  c->add_option("--group", *group, "Grouping columns, comma-separated (e.g. user,session)");
  c->add_option("--train", options->train, "Training recordings per gesture and group")
      ->capture_default_str();
  c->add_option("--templates", options->templates, "Templates per class: a count or all")
      ->capture_default_str();
  c->add_flag("--closed-set", options->closed_set, "No null class: the nearest template always wins");
  c->add_flag("--open-set", options->open_set, "Also test each recording without its own class");
  c->add_flag("--fusion", options->fusion, "Run the fusion stage first (the paper's features)");
  c->add_flag("--presegmented", options->presegmented,
              "Each recording is one whole gesture: the segmenter does not cut it");
  c->add_option("--cut", options->cut_csv,
                "Also write the recordings as the segmenter cut them to this labelled CSV");
  c->add_option("--params", options->params_json, "recognizer.dtw params as JSON");
  c->add_flag("--json", options->json, "One JSON object on stdout");
  c->add_flag("--details", options->details,
              "With --json: each test recording's nearest classes, their thresholds and the verdicts");
  tools.push_back({c, [options, group] {
                     options->group.clear();
                     for (size_t i = 0; i <= group->size();) {
                       const size_t j = std::min(group->find(',', i), group->size());
                       if (j > i) options->group.push_back(group->substr(i, j - i));
                       i = j + 1;
                     }
                     return recognizer::run_gesture_eval(*options, std::cout, std::cerr);
                   }});
}

}  // namespace marionette::cli
