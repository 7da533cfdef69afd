#include "sinks/plugin.hpp"

#include "sinks/mqtt_sink.hpp"
#include "sinks/mqtt_source.hpp"
#include "sinks/pose_replay_source.hpp"
#include "sinks/recorder_sink.hpp"
#include "sinks/vmc_sink.hpp"

#include <marionette/sdk.hpp>

namespace marionette::sinks {

MARIONETTE_DEFINE_PLUGIN(sinks_plugin_entry, "marionette-sinks", "1.0.0", vmc_sink, mqtt_sink, mqtt_source,
                         recorder_sink, pose_replay_source)

}  // namespace marionette::sinks
