// Renders the daemon's counters in the Prometheus text exposition format (version 0.0.4).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "http/server.hpp"
#include "pipeline/pipeline.hpp"
#include "registry/registry.hpp"
#include "ws/hub.hpp"

namespace marionette::daemon {

std::string render_metrics(const registry::registry& reg,
                           const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines,
                           const std::vector<std::unique_ptr<ws::hub>>& hubs, const http::server_stats& http,
                           double uptime_s);

}  // namespace marionette::daemon
