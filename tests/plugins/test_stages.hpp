// Stages that exist only for tests of the daemon: a source that emits a known sequence, a poser
// that turns every sample into a pose frame of a tiny skeleton (and a gesture event every N
// samples), and a stage that fails where it is told to. Never shipped in plugins/.
#pragma once

#include <marionette/sdk.hpp>

const mar_plugin_entry* test_stages_entry();
