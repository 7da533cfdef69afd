// The interface of the incremental wire-format parsers, and the factory that picks one by name.
#pragma once

#include "sensor/sample_checker.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

namespace marionette::sensor {

enum class wire_format { csv, json, binary };

// "csv", "json", "binary"; throws std::invalid_argument for anything else.
wire_format parse_wire_format(std::string_view name);
const char* to_string(wire_format format) noexcept;

// Settings common to every parser.
struct parser_settings {
  range_limits limits;          // physical range; beyond it a sample is dropped (out_of_range)
  std::size_t max_line = 1024;  // text formats: longest accepted line in bytes, newline excluded
  // csv: a header after sample lines starts a new stream, maybe of another sensor
  // (MAR_IMU_DISCONTINUITY | MAR_IMU_OTHER_SENSOR on the next sample). On for recordings, where it
  // marks parts spliced from different recordings; off for live streams, whose senders repeat
  // their header (UDP every 100 datagrams, a rebooting board).
  bool headers_split_streams = false;
};

// Reads one source's byte stream in chunks of any size (a chunk may end in the middle of a line
// or frame) and hands validated samples to a receiver. Not thread-safe: one parser per source.
class sample_parser {
 public:
  explicit sample_parser(const parser_settings& settings) : checker_(settings.limits) {}
  virtual ~sample_parser() = default;

  // Consume bytes received at host time host_t (seconds, host clock).
  virtual void feed(std::string_view bytes, double host_t, sample_receiver& out) = 0;
  // The stream (or datagram) ended: a last line without a newline is parsed now.
  virtual void finish(double host_t, sample_receiver& out) = 0;
  // Forget partial input and the previous sample (a new connection of the same source).
  virtual void reset() { checker_.reset(); }

 protected:
  void deliver(raw_sample& raw, double host_t, sample_receiver& out) { checker_.check(raw, host_t, out); }

 private:
  sample_checker checker_;
};

std::unique_ptr<sample_parser> make_parser(wire_format format, const parser_settings& settings);

}  // namespace marionette::sensor
