// What every sensor stage shares: the common params (format, range limits, line limit, record),
// a parser per source, counters and the "connected" gauge, the recorder tee, and the I/O thread.
#pragma once

#include "sensor/recorder.hpp"
#include "sensor/sample_parser.hpp"

#include <marionette/host_port.hpp>
#include <marionette/sdk.hpp>

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

namespace marionette::sensor {

// The JSON Schema properties every sensor stage takes (a fragment inside "properties").
#define MARIONETTE_SENSOR_COMMON_PROPERTIES                                                                                                                  \
  R"("format": {"type": "string", "enum": ["csv", "json", "binary"], "default": "csv", "description": "wire format, see docs/protocol.md"},)"                \
  R"("gyro_range_dps": {"type": "number", "exclusiveMinimum": 0, "default": 2000, "description": "samples with |gyro| above this many deg/s are dropped"},)" \
  R"("accel_range_g": {"type": "number", "exclusiveMinimum": 0, "default": 16, "description": "samples with |accel| above this many g are dropped"},)"       \
  R"("mag_range_ut": {"type": "number", "exclusiveMinimum": 0, "default": 4900, "description": "samples with |mag| above this many uT are dropped"},)"       \
  R"("max_line": {"type": "integer", "minimum": 16, "maximum": 65536, "default": 1024, "description": "longest text line accepted, bytes"},)"                \
  R"("record": {"type": "string", "default": "", "description": "tee every accepted sample to this csv file, relative to the data dir of the stage; empty = off"})"

// The common params, read from the params object (defaults as in the schema).
struct source_settings {
  wire_format format = wire_format::csv;
  parser_settings parser;
  std::string record;  // "" = no recording

  // Throws sdk::bad_params naming the field.
  static source_settings from_json(const nlohmann::json& params);
};

using sdk::host_port;  // "host:port" params (api/marionette/host_port.hpp)

// Runs one io_context on one thread, from start() to stop(). Thread-safe: start/stop on the
// control thread, context() used by handlers on the I/O thread.
class io_thread {
 public:
  io_thread() = default;
  ~io_thread() { stop(); }
  boost::asio::io_context& context() { return io_; }
  void start();
  void stop();  // stops the context and joins; handlers never run after it returns

 private:
  boost::asio::io_context io_;
  std::optional<boost::asio::executor_work_guard<boost::asio::io_context::executor_type>> work_;
  std::thread thread_;
};

// Base of the sensor stages: forwards parsed samples to the host (and the recorder), counts
// drops per reason ("dropped"), "sequence_gaps", "sequence_missing", "garbage_bytes" and
// "time_resyncs" (the clock taken up again after a jump, sample_checker), and
// sets the "connected" gauge. Its sample_receiver functions run on the stage's I/O thread;
// everything they call on the host is [any-thread], and the recorder is thread-safe.
class source_stage : public sdk::stage, protected sample_receiver {
 public:
  source_stage(sdk::host_ref host, const nlohmann::json& params);

  // Starts the recorder when `record` is set; derived stages call it first in start().
  void start() override;
  // Stops the recorder; derived stages call it last in stop().
  void stop() override;

  // The recorder of this stage (for POST /api/recordings/sensor): start(path)/stop().
  recorder& recording() { return recorder_; }
  const source_settings& settings() const { return settings_; }

 protected:
  std::unique_ptr<sample_parser> new_parser() const {
    return make_parser(settings_.format, settings_.parser);
  }
  void set_connected(bool connected);

  void on_sample(const mar_imu_sample& sample) override;
  void on_drop(drop_reason reason) override;
  void on_sequence_gap(uint64_t missing) override;
  void on_garbage(uint64_t bytes) override;
  void on_resync() override;

 private:
  source_settings settings_;
  recorder recorder_;
};

}  // namespace marionette::sensor
