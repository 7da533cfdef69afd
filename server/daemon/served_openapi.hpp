// The OpenAPI document GET /api/openapi.yaml serves: the daemon's own (api/openapi.yaml, built in)
// with the routes of the stages that run, each at its pattern and at its instance's prefix
// (/api/pipelines/{pipeline}/stages/{id}/...), as the stage's marionette.openapi/1 describes them;
// a route it does not describe gets a generated entry. Built once at start-up, after the pipelines.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "pipeline/pipeline.hpp"

namespace marionette::daemon {

std::string served_openapi_document(const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines);

}  // namespace marionette::daemon
