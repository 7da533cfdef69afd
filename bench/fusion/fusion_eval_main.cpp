// A stand-alone front end of run_fusion_eval() (the same function `marionette fusion-eval` calls),
// so the figures in docs/fusion.md can be reproduced from the fusion targets alone:
//   build-fusion/bin/marionette_fusion_eval --all ../shared/data/broad [--filter paper]
//       [--params '{"kp": 0.74, "ki": 0.0012}'] [--json]
#include <CLI/CLI.hpp>

#include <iostream>

#include "fusion_eval.hpp"

int main(int argc, char** argv) {
  marionette::fusion::fusion_eval_options options;
  CLI::App app{"runs the fusion stage over BROAD-style CSV recordings and prints the RMSE"};
  app.add_option("--csv", options.csv, "one recording");
  app.add_option("--all", options.all_dir, "every .csv recording in a folder");
  app.add_option("--filter", options.filter, "robust or paper");
  app.add_option("--params", options.params_json, "stage parameters, a JSON object");
  app.add_flag("--json", options.json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);
  return marionette::fusion::run_fusion_eval(options, std::cout, std::cerr);
}
