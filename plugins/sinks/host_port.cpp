#include "sinks/host_port.hpp"

#include <charconv>

namespace marionette::sinks {

host_port host_port::parse(const std::string& text, const char* field) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw sdk::bad_params(std::string(field) + ": expected \"host:port\", got \"" + text + "\"");
  host_port hp;
  hp.host = text.substr(0, colon);
  if (hp.host.size() >= 2 && hp.host.front() == '[' && hp.host.back() == ']')
    hp.host = hp.host.substr(1, hp.host.size() - 2);
  unsigned value = 0;
  const char* first = text.data() + colon + 1;
  const char* last = text.data() + text.size();
  const auto [end, ec] = std::from_chars(first, last, value);
  if (ec != std::errc() || end != last || value > 65535)
    throw sdk::bad_params(std::string(field) + ": port \"" + std::string(first, last) +
                          "\" is not a number from 0 to 65535");
  hp.port = static_cast<uint16_t>(value);
  return hp;
}

}  // namespace marionette::sinks
