// The live sensor view of one pipeline: every raw sample of its sensor stages goes through a
// sensor_check::sensor_monitor, and its report (rate, drops by reason, norms, the checks with
// what to do) is served by GET /api/sensor and sent once a second on the /ws topic "sensor".
//
// Thread-safety: on_sample, on_replaced, each_second and report run on the pipeline thread only.
#pragma once

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "http/types.hpp"
#include "pipeline/pipeline.hpp"
#include "sensor_check/sensor_monitor.hpp"
#include "ws/hub.hpp"

namespace marionette::daemon {

class sensor_watch {
 public:
  sensor_watch(pipeline::pipeline& p, ws::hub& hub);

  // [pipeline-thread] A message some stage emitted (the pipeline's observer).
  void on_message(const mar_message& m, const pipeline::stage_slot& source);
  // [pipeline-thread] A stage was replaced: a new sensor starts a new view.
  void on_replaced(const pipeline::stage_slot& slot);
  // [pipeline-thread] Sends the reports to the clients of the "sensor" topic.
  void each_second();
  // [pipeline-thread] The report of sensor stage `id` ("" = the first), or null when there is none.
  nlohmann::json report(const std::string& id);

 private:
  pipeline::pipeline& pipeline_;
  ws::hub& hub_;
  std::map<const pipeline::stage_slot*, std::unique_ptr<sensor_check::sensor_monitor>> monitors_;
};

// GET /api/sensor?pipeline=&stage=: the report, made on the pipeline's thread.
void add_sensor_routes(http::route_table& routes, const std::map<std::string, sensor_watch*>& watches,
                       const std::map<std::string, pipeline::pipeline*>& pipelines,
                       std::string first_pipeline);

}  // namespace marionette::daemon
