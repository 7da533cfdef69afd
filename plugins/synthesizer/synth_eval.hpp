// synth-eval: synthesizes a clip with components from a style clip, a gesture recording or (with
// neither) the clip's own mirrored limbs, and prints the quality metrics (DESIGN section 4).
#pragma once

#include <iosfwd>
#include <string>

namespace marionette::synthesizer {

struct synth_eval_options {
  std::string clip;          // BVH file
  std::string style;         // BVH file (optional)
  std::string gesture;       // gesture CSV (DESIGN 7.3; qw..qz or gx..gz columns), first recording
  std::string joints;        // comma-separated groups or bones; default rightLeg
  std::string mapping_json;  // a mapping object: joints, operation, alpha, components
  double alpha = 0.5;
  bool json = false;
};

// 0 on success, 2 with a message on err for bad input.
int run_synth_eval(const synth_eval_options& options, std::ostream& out, std::ostream& err);

}  // namespace marionette::synthesizer
