#include "sensor/plugin.hpp"

#include "sensor/replay_source.hpp"
#include "sensor/serial_source.hpp"
#include "sensor/tcp_source.hpp"
#include "sensor/udp_source.hpp"

namespace marionette::sensor {

MARIONETTE_DEFINE_PLUGIN(sensor_plugin_entry, "marionette-sensors", "1.0.0", tcp_source, udp_source,
                         serial_source, replay_source)

}  // namespace marionette::sensor
