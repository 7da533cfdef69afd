// "host:port" parameters of the sink stages.
#pragma once

#include <marionette/sdk.hpp>

#include <cstdint>
#include <string>

namespace marionette::sinks {

// "host:port" or "[v6addr]:port". Thread-safe (a value type).
struct host_port {
  std::string host;
  uint16_t port = 0;
  // Throws sdk::bad_params naming field when text is malformed.
  static host_port parse(const std::string& text, const char* field);
};

}  // namespace marionette::sinks
