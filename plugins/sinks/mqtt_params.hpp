// The broker params sink.mqtt and sensor.mqtt share.
#pragma once

#include "sinks/mqtt_client.hpp"

#include <nlohmann/json.hpp>

namespace marionette::sinks {

// The JSON Schema properties of a broker connection (a fragment inside "properties").
#define MARIONETTE_MQTT_BROKER_PROPERTIES                                                                                                                                      \
  R"("broker": {"type": "string", "default": "127.0.0.1:1883", "description": "host:port of the MQTT broker"},)"                                                               \
  R"("client_id": {"type": "string", "maxLength": 128, "default": "", "description": "MQTT client id; empty = a random one"},)"                                                \
  R"("username": {"type": "string", "default": "", "description": "user name; empty = anonymous"},)"                                                                           \
  R"("password": {"type": "string", "default": "", "description": "password, used with username"},)"                                                                           \
  R"("keepalive_s": {"type": "integer", "minimum": 5, "maximum": 3600, "default": 10, "description": "keep-alive interval; a dead broker is noticed within 1.5 times this"},)" \
  R"("reconnect_min_s": {"type": "integer", "minimum": 1, "maximum": 3600, "default": 1, "description": "first reconnection attempt after this long"},)"                       \
  R"("reconnect_max_s": {"type": "integer", "minimum": 1, "maximum": 3600, "default": 30, "description": "reconnection attempts back off exponentially up to this"},)"         \
  R"("qos": {"type": "integer", "enum": [0, 1, 2], "default": 0, "description": "MQTT quality of service"})"

// Reads the broker properties (defaults as in the schema); throws sdk::bad_params naming a field.
mqtt_settings mqtt_settings_from_json(const nlohmann::json& params);
// Reads "qos"; throws sdk::bad_params.
int mqtt_qos_from_json(const nlohmann::json& params);

}  // namespace marionette::sinks
