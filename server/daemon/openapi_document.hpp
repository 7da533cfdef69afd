// The OpenAPI 3 document of the daemon (api/openapi.yaml), embedded at build time so that
// GET /api/openapi.yaml serves the document the binary was built with, from a build tree or an
// install alike. Immutable; thread-safe.
#pragma once

#include <string_view>

namespace marionette::daemon {

// The YAML text, as in api/openapi.yaml.
std::string_view openapi_document();

}  // namespace marionette::daemon
