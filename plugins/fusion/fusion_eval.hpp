// The fusion eval behind `marionette fusion-eval`: runs the fusion stage's engine over BROAD-style
// CSV recordings (DESIGN 7.2) and prints BROAD's RMSE and the throughput. Thread-safe (no shared
// state).
#pragma once

#include <iosfwd>
#include <string>

#include "broad_csv.hpp"
#include "broad_metric.hpp"
#include "fusion_params.hpp"

namespace marionette::fusion {

struct fusion_eval_options {
  std::string csv;                // one recording
  std::string all_dir;            // or every *.csv in this folder
  std::string filter = "robust";  // robust | paper (overrides params' mode)
  std::string params_json = "{}";
  bool json = false;  // one JSON object on out
};

struct fusion_eval_result {
  std::size_t samples = 0;          // samples processed
  rmse_accumulator rmse;            // over the scored samples
  double samples_per_second = 0.0;  // engine updates per second of this thread's CPU time
};

// Runs the engine with settings over a recording and scores it.
fusion_eval_result evaluate_recording(const broad_recording& recording, const fusion_settings& settings);

// Returns 0, or 2 with a message on err for bad input (missing file, bad column, bad params).
int run_fusion_eval(const fusion_eval_options& options, std::ostream& out, std::ostream& err);

}  // namespace marionette::fusion
