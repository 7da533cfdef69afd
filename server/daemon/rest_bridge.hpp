// Serves the REST routes that stages offer through the marionette.rest/1 extension: each request
// is carried to the stage's pipeline thread, handed to the stage as a mar_http_request, and the
// stage's answer goes back to the client. Also lists every route the server serves.
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "http/types.hpp"
#include "pipeline/pipeline.hpp"

namespace marionette::daemon {

// The REST requests waiting for one pipeline's thread, bounded: a client that sends faster than
// the stages answer gets 503s instead of growing a queue without end. Thread-safe.
class rest_queue {
 public:
  explicit rest_queue(uint32_t limit) : limit_(limit) {}
  // Takes a place in the queue; false (and counted) when it is full.
  bool enter();
  void leave() { pending_.fetch_sub(1); }
  void abandoned() { abandoned_.fetch_add(1); }

  uint32_t limit() const { return limit_; }
  uint32_t pending() const { return pending_.load(); }
  uint64_t refused() const { return refused_.load(); }
  uint64_t abandoned_total() const { return abandoned_.load(); }

 private:
  const uint32_t limit_;
  std::atomic<uint32_t> pending_{0};
  std::atomic<uint64_t> refused_{0}, abandoned_{0};
};

// Where a stage instance's route is served besides its own pattern: "/api/templates" of stage
// "recognizer" in pipeline "default" is /api/pipelines/default/stages/recognizer/templates.
// nullopt for a pattern outside /api/.
std::optional<std::string> instance_pattern(std::string_view pipeline, std::string_view stage,
                                            std::string_view pattern);

// Adds every route of every live stage of `p` to `routes`, at the instance's own prefix and at its
// pattern (which goes to the first stage that offers it), and GET /api/routes once. Requests wait in
// `queue` for the pipeline's thread: over its limit they are answered 503 at once, and one whose
// client hung up while it waited is skipped.
void add_stage_routes(pipeline::pipeline& p, http::route_table& routes, std::shared_ptr<rest_queue> queue);

// Why `next` may not replace the slot's instance at runtime: the routes were added at start-up, so
// a replacement must serve the same ones (method, pattern, token and body type). nullopt when it does.
std::optional<std::string> routes_differ(const pipeline::stage_slot& slot, const mar_stage& next);

// Adds GET /api/routes (if absent): every route of the table as it is when the request comes,
// so routes added later (the daemon's own) are listed too.
void add_route_listing(http::route_table& routes);

}  // namespace marionette::daemon
