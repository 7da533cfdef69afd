// The sensor plugin's entry (all four sensor stages), for static registration in tests and for
// module.cpp, which exports it.
#pragma once

#include <marionette/plugin.h>

namespace marionette::sensor {

const mar_plugin_entry* sensor_plugin_entry();

}  // namespace marionette::sensor
