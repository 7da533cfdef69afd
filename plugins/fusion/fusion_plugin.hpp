// The fusion plugin's entry (static registration for tests; module.cpp exports it).
#pragma once

#include <marionette/plugin.h>

const mar_plugin_entry* marionette_fusion_plugin_entry();
