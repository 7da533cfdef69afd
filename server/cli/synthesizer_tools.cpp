#include <iostream>

#include "cli/commands.hpp"
#include "synth_eval.hpp"

namespace marionette::cli {

void add_synthesizer_tools(CLI::App& app, tool_list& tools) {
  auto options = std::make_shared<synthesizer::synth_eval_options>();
  auto* c = app.add_subcommand("synth-eval",
                               "Synthesize a clip with components from a style and print quality metrics");
  c->add_option("--clip", options->clip, "BVH clip")->required();
  c->add_option("--style", options->style, "BVH clip whose components give the style");
  c->add_option("--gesture", options->gesture, "A gesture recording (CSV) whose components give the style");
  c->add_option("--joints", options->joints, "Joint groups or bones, comma-separated");
  c->add_option("--mapping", options->mapping_json, "A mapping as JSON");
  c->add_option("--alpha", options->alpha, "Blend weight of equation 23")->capture_default_str();
  c->add_flag("--json", options->json, "One JSON object on stdout");
  tools.push_back({c, [options] { return synthesizer::run_synth_eval(*options, std::cout, std::cerr); }});
}

}  // namespace marionette::cli
