// The loadable module of the recognizer plugin: exports the entry of recognizer_stage.
#include "recognizer_stage.hpp"

MARIONETTE_EXPORT_PLUGIN(marionette::recognizer::recognizer_plugin_entry)
