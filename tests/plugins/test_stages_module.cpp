#include "test_stages.hpp"

MARIONETTE_EXPORT_PLUGIN(test_stages_entry)
