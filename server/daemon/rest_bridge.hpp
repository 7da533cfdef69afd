// Serves the REST routes that stages offer through the marionette.rest/1 extension: each request
// is carried to the stage's pipeline thread, handed to the stage as a mar_http_request, and the
// stage's answer goes back to the client.
#pragma once

#include "http/types.hpp"
#include "pipeline/pipeline.hpp"

namespace marionette::daemon {

// Adds every route of every live stage of `p` to `routes` (a method and pattern already in the
// table is left to its first owner, with a warning).
void add_stage_routes(pipeline::pipeline& p, http::route_table& routes);

}  // namespace marionette::daemon
