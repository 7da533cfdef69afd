// The sinks plugin's entry (sink.vmc, sink.mqtt, sensor.mqtt, sink.recorder), for static registration in
// tests and for module.cpp, which exports it.
#pragma once

#include <marionette/plugin.h>

namespace marionette::sinks {

const mar_plugin_entry* sinks_plugin_entry();

}  // namespace marionette::sinks
