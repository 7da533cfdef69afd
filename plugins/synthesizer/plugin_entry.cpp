// The synthesizer plugin's entry (registered statically by tests, exported by module.cpp).
#include "plugin_entry.hpp"

#include "ica_stage.hpp"

MARIONETTE_DEFINE_PLUGIN(marionette_synthesizer_plugin_entry, "marionette-synthesizer", "0.1.0",
                         marionette::synthesizer::ica_stage)
