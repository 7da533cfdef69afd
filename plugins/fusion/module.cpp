// The loadable module of the fusion plugin: exports the entry defined in the core.
#include <marionette/sdk.hpp>

#include "fusion_plugin.hpp"

MARIONETTE_EXPORT_PLUGIN(marionette_fusion_plugin_entry)
