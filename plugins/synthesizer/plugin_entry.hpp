// Entry of the synthesizer plugin: the stages it offers (synthesizer.ica).
#pragma once

#include <marionette/plugin.h>

const mar_plugin_entry* marionette_synthesizer_plugin_entry();
