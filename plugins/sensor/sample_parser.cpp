#include "sensor/sample_parser.hpp"

#include "sensor/binary_codec.hpp"
#include "sensor/csv_parser.hpp"
#include "sensor/json_parser.hpp"

#include <stdexcept>

namespace marionette::sensor {

wire_format parse_wire_format(std::string_view name) {
  if (name == "csv") return wire_format::csv;
  if (name == "json") return wire_format::json;
  if (name == "binary") return wire_format::binary;
  throw std::invalid_argument("unknown format \"" + std::string(name) + "\" (expected csv, json or binary)");
}

const char* to_string(wire_format format) noexcept {
  switch (format) {
    case wire_format::csv:
      return "csv";
    case wire_format::json:
      return "json";
    case wire_format::binary:
      return "binary";
  }
  return "unknown";
}

std::unique_ptr<sample_parser> make_parser(wire_format format, const parser_settings& settings) {
  switch (format) {
    case wire_format::csv:
      return std::make_unique<csv_parser>(settings);
    case wire_format::json:
      return std::make_unique<json_parser>(settings);
    case wire_format::binary:
      return std::make_unique<binary_parser>(settings);
  }
  return nullptr;
}

}  // namespace marionette::sensor
