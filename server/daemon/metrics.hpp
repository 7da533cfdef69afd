// Renders the daemon's counters in the Prometheus text exposition format (version 0.0.4).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "daemon/rest_bridge.hpp"
#include "http/server.hpp"
#include "pipeline/pipeline.hpp"
#include "registry/registry.hpp"
#include "ws/hub.hpp"

namespace marionette::daemon {

// `rest`: each pipeline's REST queue, by pipeline name.
std::string render_metrics(const registry::registry& reg,
                           const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines,
                           const std::map<std::string, std::shared_ptr<rest_queue>>& rest,
                           const std::vector<std::unique_ptr<ws::hub>>& hubs, const http::server_stats& http,
                           double uptime_s);

}  // namespace marionette::daemon
