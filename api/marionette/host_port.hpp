// "host:port" parameters of stages (a sensor to listen on or connect to, a VMC target, a broker),
// parsed one way for every plugin so their errors read the same.
#pragma once

#include <marionette/sdk.hpp>

#include <charconv>
#include <cstdint>
#include <string>

namespace marionette::sdk {

// "host:port" or "[v6addr]:port"; port 0 is allowed (any free port). A value type.
struct host_port {
  std::string host;
  uint16_t port = 0;

  // Throws bad_params naming `field` when text is malformed.
  static host_port parse(const std::string& text, const char* field) {
    const std::size_t colon = text.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
      throw bad_params(std::string(field) + ": expected \"host:port\", got \"" + text + "\"");
    host_port hp;
    hp.host = text.substr(0, colon);
    if (hp.host.size() >= 2 && hp.host.front() == '[' && hp.host.back() == ']')
      hp.host = hp.host.substr(1, hp.host.size() - 2);
    unsigned value = 0;
    const char* first = text.data() + colon + 1;
    const char* last = text.data() + text.size();
    const auto [end, ec] = std::from_chars(first, last, value);
    if (ec != std::errc() || end != last || value > 65535)
      throw bad_params(std::string(field) + ": port \"" + std::string(first, last) +
                       "\" is not a number from 0 to 65535");
    hp.port = static_cast<uint16_t>(value);
    return hp;
  }
};

}  // namespace marionette::sdk
