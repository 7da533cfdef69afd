#include "sinks/mqtt_params.hpp"

#include <marionette/host_port.hpp>

#include <marionette/sdk.hpp>

namespace marionette::sinks {

mqtt_settings mqtt_settings_from_json(const nlohmann::json& params) {
  mqtt_settings s;
  const sdk::host_port broker =
      sdk::host_port::parse(params.value("broker", std::string("127.0.0.1:1883")), "broker");
  if (broker.port == 0) throw sdk::bad_params("broker: port must not be 0");
  s.host = broker.host;
  s.port = broker.port;
  s.client_id = params.value("client_id", std::string());
  s.username = params.value("username", std::string());
  s.password = params.value("password", std::string());
  s.keepalive_s = params.value("keepalive_s", 10);
  s.reconnect_min_s = params.value("reconnect_min_s", 1u);
  s.reconnect_max_s = params.value("reconnect_max_s", 30u);
  if (s.keepalive_s < 5) throw sdk::bad_params("keepalive_s: must be at least 5");
  if (s.reconnect_min_s < 1) throw sdk::bad_params("reconnect_min_s: must be at least 1");
  if (s.reconnect_max_s < s.reconnect_min_s)
    throw sdk::bad_params("reconnect_max_s: must not be less than reconnect_min_s");
  if (!s.password.empty() && s.username.empty()) throw sdk::bad_params("password: needs a username");
  return s;
}

int mqtt_qos_from_json(const nlohmann::json& params) {
  const int qos = params.value("qos", 0);
  if (qos < 0 || qos > 2) throw sdk::bad_params("qos: must be 0, 1 or 2");
  return qos;
}

}  // namespace marionette::sinks
