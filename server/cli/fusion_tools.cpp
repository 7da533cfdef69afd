#include <iostream>

#include "cli/commands.hpp"
#include "fusion_eval.hpp"

namespace marionette::cli {

void add_fusion_tools(CLI::App& app, tool_list& tools) {
  auto options = std::make_shared<fusion::fusion_eval_options>();
  auto* c =
      app.add_subcommand("fusion-eval", "Run the fusion stage over a ground-truth CSV and print the RMSE");
  c->add_option("--csv", options->csv, "A BROAD-style recording (DESIGN.md 7.2)");
  c->add_option("--all", options->all_dir, "Every *.csv in this folder: a per-trial table and the mean");
  c->add_option("--filter", options->filter, "paper or robust")->capture_default_str();
  c->add_option("--params", options->params_json, "Stage params as JSON")->capture_default_str();
  c->add_flag("--json", options->json, "One JSON object on stdout");
  tools.push_back({c, [options] { return fusion::run_fusion_eval(*options, std::cout, std::cerr); }});
}

}  // namespace marionette::cli
