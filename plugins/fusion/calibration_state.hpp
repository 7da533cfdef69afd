// The state a live calibration procedure is in, as the page shows it. Plain values: thread-safe.
#pragma once

namespace marionette::fusion {

enum class calibration_state {
  waiting_for_rest,  // the procedure needs the sensor still and it is not yet
  collecting,        // gathering samples; progress() says how far
  done,              // a result is ready
  failed             // refused or timed out; reason() says why
};

inline const char* to_string(calibration_state s) {
  switch (s) {
    case calibration_state::waiting_for_rest:
      return "waiting_for_rest";
    case calibration_state::collecting:
      return "collecting";
    case calibration_state::done:
      return "done";
    case calibration_state::failed:
      return "failed";
  }
  return "unknown";
}

}  // namespace marionette::fusion
