// The loadable module: exports the synthesizer plugin's entry symbol.
#include "plugin_entry.hpp"

#include <marionette/sdk.hpp>

MARIONETTE_EXPORT_PLUGIN(marionette_synthesizer_plugin_entry)
