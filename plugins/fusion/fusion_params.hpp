// The parameters of the fusion.complementary stage: their JSON Schema (what the daemon validates)
// and the parser into settings structs (which the eval uses directly, so it checks everything the
// schema says too). Pure functions: thread-safe.
#pragma once

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "paper_filter.hpp"
#include "preprocessing.hpp"
#include "robust_settings.hpp"

namespace marionette::fusion {

enum class filter_mode { robust, paper };

struct fusion_settings {
  filter_mode mode = filter_mode::robust;
  paper_settings paper;    // mode paper: kp, ki
  robust_settings robust;  // mode robust
  preprocess_settings preprocess;
  bool use_mag = true;       // false: the magnetometer is ignored (heading from the gyro alone)
  double gravity = 9.81;     // m/s^2, G of equation 12
  bool persist_bias = true;  // robust: save the gyro bias under the stage's data dir, restore it
};

// A parameter that is missing its constraint; the message starts with the field's path.
class params_error : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The JSON Schema text of the parameters (the subset the daemon understands).
const char* fusion_params_schema();
// Parses params (an object; missing fields take their defaults). Throws params_error.
fusion_settings parse_fusion_params(const nlohmann::json& params);

}  // namespace marionette::fusion
