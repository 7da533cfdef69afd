// The loadable module marionette_sinks.so: exports the sinks plugin's entry.
#include "sinks/plugin.hpp"

#include <marionette/sdk.hpp>

MARIONETTE_EXPORT_PLUGIN(marionette::sinks::sinks_plugin_entry)
