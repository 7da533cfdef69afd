// Serves the REST routes that stages offer through the marionette.rest/1 extension: each request
// is carried to the stage's pipeline thread, handed to the stage as a mar_http_request, and the
// stage's answer goes back to the client. Also lists every route the server serves.
#pragma once

#include "http/types.hpp"
#include "pipeline/pipeline.hpp"

namespace marionette::daemon {

// Adds every route of every live stage of `p` to `routes` (a method and pattern already in the
// table is left to its first owner, with a warning), and GET /api/routes once.
void add_stage_routes(pipeline::pipeline& p, http::route_table& routes);

// Adds GET /api/routes (if absent): every route of the table as it is when the request comes,
// so routes added later (the daemon's own) are listed too.
void add_route_listing(http::route_table& routes);

}  // namespace marionette::daemon
