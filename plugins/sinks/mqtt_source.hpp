// sensor.mqtt: IMU samples from an MQTT topic (one topic per sensor). Each message holds whole
// csv or json lines (the message's end ends its last line) or whole binary frames, in the wire
// formats of docs/protocol.md, read with the sensor plugin's parsers.
#pragma once

#include "sinks/mqtt_client.hpp"
#include "sinks/mqtt_params.hpp"

#include "sensor/source_stage.hpp"

#include <memory>
#include <string>

namespace marionette::sinks {

// Counters as the other sensors ("dropped" per reason, "sequence_gaps", ...), plus "messages"
// (MQTT messages received) and "reconnects"; gauges "connected" (to the broker) and "subscribed" (the broker
// acknowledged the topic). Parsing runs on the client's one network thread, which alone uses the parser; the
// host calls it makes are [any-thread].
class mqtt_source final : public sensor::source_stage {
 public:
  static constexpr sdk::stage_info info{
      "sensor.mqtt",
      MAR_KIND_SENSOR,
      "1.0.0",
      "IMU samples from an MQTT topic",
      R"({"type": "object", "additionalProperties": false, "required": ["topic"], "properties": {)"
      R"("topic": {"type": "string", "minLength": 1, "description": "the sensor's topic, e.g. marionette/sensors/left-hand; one sensor per topic, no wildcards"},)" MARIONETTE_MQTT_BROKER_PROPERTIES
      "," MARIONETTE_SENSOR_COMMON_PROPERTIES "}}",
      0,
      MAR_MASK(MAR_MSG_IMU)};

  mqtt_source(sdk::host_ref host, const nlohmann::json& params);
  ~mqtt_source() override;

  void start() override;
  void stop() override;

  bool connected() const { return client_->connected(); }

 private:
  void on_payload(std::string_view payload);

  std::string topic_;
  std::unique_ptr<sensor::sample_parser> parser_;
  std::unique_ptr<mqtt_client> client_;
};

}  // namespace marionette::sinks
