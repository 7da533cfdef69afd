// The loadable module marionette_sensor.so: exports the sensor plugin's entry.
#include "sensor/plugin.hpp"

#include <marionette/sdk.hpp>

MARIONETTE_EXPORT_PLUGIN(marionette::sensor::sensor_plugin_entry)
