#include "daemon/metrics.hpp"

#include <fmt/format.h>

#include <iterator>
#include <map>

namespace marionette::daemon {

namespace {

std::string escape(std::string_view v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"')
      out += {'\\', c};
    else if (c == '\n')
      out += "\\n";
    else
      out += c;
  }
  return out;
}

// Collects samples per metric so each family is written once with its HELP and TYPE.
class exposition {
 public:
  void add(const std::string& name, const char* type, const char* help, const std::string& labels,
           double value) {
    auto& f = families_[name];
    f.type = type;
    f.help = help;
    f.samples.push_back({"", labels, value});
  }
  // A histogram's series: <name>_bucket per upper bound (le), <name>_sum and <name>_count.
  void add_histogram(const std::string& name, const char* help, const std::string& labels,
                     const stats::histogram_snapshot& h) {
    auto& f = families_[name];
    f.type = "histogram";
    f.help = help;
    const std::string sep = labels.empty() ? "" : ",";
    for (std::size_t i = 0; i <= h.bounds.size(); ++i) {
      const std::string le = i < h.bounds.size() ? fmt::format("{}", h.bounds[i]) : "+Inf";
      f.samples.push_back(
          {"_bucket", fmt::format("{}{}le=\"{}\"", labels, sep, le), static_cast<double>(h.cumulative[i])});
    }
    f.samples.push_back({"_sum", labels, h.sum});
    f.samples.push_back({"_count", labels, static_cast<double>(h.count)});
  }
  std::string render() const {
    fmt::memory_buffer out;
    for (const auto& [name, f] : families_) {
      fmt::format_to(std::back_inserter(out), "# HELP {} {}\n# TYPE {} {}\n", name, f.help, name, f.type);
      for (const auto& [suffix, labels, value] : f.samples) {
        if (labels.empty())
          fmt::format_to(std::back_inserter(out), "{}{} {}\n", name, suffix, value);
        else
          fmt::format_to(std::back_inserter(out), "{}{}{{{}}} {}\n", name, suffix, labels, value);
      }
    }
    return fmt::to_string(out);
  }

 private:
  struct sample {
    const char* suffix;  // "" or a histogram's _bucket, _sum, _count
    std::string labels;
    double value;
  };
  struct family {
    const char* type;
    const char* help;
    std::vector<sample> samples;
  };
  std::map<std::string, family> families_;
};

}  // namespace

std::string render_metrics(const registry::registry& reg,
                           const std::vector<std::unique_ptr<pipeline::pipeline>>& pipelines,
                           const std::map<std::string, std::shared_ptr<rest_queue>>& rest,
                           const std::vector<std::unique_ptr<ws::hub>>& hubs, const http::server_stats& http,
                           double uptime_s) {
  exposition e;
  e.add("marionette_up", "gauge", "1 while the daemon serves.", "", 1);
  e.add("marionette_uptime_seconds", "gauge", "Seconds since the daemon started.", "", uptime_s);

  std::map<std::string, int> module_statuses;
  for (const auto& m : reg.modules()) ++module_statuses[std::string(registry::to_string(m->status))];
  for (const auto& [status, n] : module_statuses)
    e.add("marionette_plugin_modules", "gauge", "Plugin modules by load status.",
          fmt::format("status=\"{}\"", status), n);

  for (const auto& p : pipelines) {
    const std::string pl = escape(p->name());
    const auto layout = p->lock_layout();
    for (const auto& slot : p->stages()) {
      const auto c = slot->counters.snapshot();
      const std::string labels = fmt::format("pipeline=\"{}\",stage=\"{}\"", pl, escape(slot->config.id));
      e.add("marionette_stage_received_total", "counter", "Messages delivered to the stage.", labels,
            static_cast<double>(c.received));
      e.add("marionette_stage_emitted_total", "counter", "Messages the stage emitted.", labels,
            static_cast<double>(c.emitted));
      e.add("marionette_stage_dropped_total", "counter", "Messages or samples the stage dropped.", labels,
            static_cast<double>(c.dropped));
      e.add("marionette_stage_errors_total", "counter", "Errors the stage reported.", labels,
            static_cast<double>(c.errors));
      e.add("marionette_stage_up", "gauge", "1 when the stage runs.", labels,
            slot->status == pipeline::stage_status::ok ? 1 : 0);
      // A counter without a reason has no reason label (not an empty one).
      for (const auto& [key, value] : c.named)
        e.add("marionette_stage_events_total", "counter", "Named counters of a stage, per reason.",
              key.second.empty() ? fmt::format("{},name=\"{}\"", labels, escape(key.first))
                                 : fmt::format("{},name=\"{}\",reason=\"{}\"", labels, escape(key.first),
                                               escape(key.second)),
              static_cast<double>(value));
      e.add_histogram("marionette_stage_process_seconds",
                      "A stage's own time per message, without the later stages it delivered to.", labels,
                      slot->process_seconds.snapshot());
      for (const auto& [name, value] : c.gauges)
        e.add("marionette_stage_value", "gauge", "Values a stage reports, by name (such as connected).",
              fmt::format("{},name=\"{}\"", labels, escape(name)), value);
    }
    const std::string labels = fmt::format("pipeline=\"{}\"", pl);
    e.add("marionette_pipeline_queue_pending", "gauge", "Messages from source threads waiting.", labels,
          p->queue_pending());
    e.add("marionette_pipeline_queue_dropped_total", "counter", "Messages dropped on a full pipeline queue.",
          labels, static_cast<double>(p->queue_dropped()));
    e.add_histogram("marionette_pipeline_posted_seconds",
                    "The pipeline thread's time per job posted to it: REST requests, stages' own work.",
                    labels, p->posted_seconds());
    e.add_histogram("marionette_pipeline_sample_to_pose_seconds",
                    "From a sensor sample's arrival to each pose it caused leaving the pipeline.", labels,
                    p->sample_to_pose());
    if (auto it = rest.find(p->name()); it != rest.end()) {
      const rest_queue& q = *it->second;
      e.add("marionette_rest_queue_pending", "gauge", "REST requests waiting for the pipeline's thread.",
            labels, q.pending());
      e.add("marionette_rest_queue_refused_total", "counter", "REST requests answered 503 on a full queue.",
            labels, static_cast<double>(q.refused()));
      e.add("marionette_rest_queue_abandoned_total", "counter",
            "Queued REST requests skipped because their client had gone.", labels,
            static_cast<double>(q.abandoned_total()));
    }
  }

  for (const auto& h : hubs) {
    const auto s = h->stats();
    const std::string labels = fmt::format("pipeline=\"{}\"", escape(h->pipeline()));
    e.add("marionette_ws_clients", "gauge", "Connected WebSocket clients.", labels,
          static_cast<double>(s.clients));
    e.add("marionette_ws_connections_total", "counter", "WebSocket clients that connected.", labels,
          static_cast<double>(s.connected_total));
    e.add("marionette_ws_frames_sent_total", "counter", "Messages written to WebSocket clients.", labels,
          static_cast<double>(s.frames_sent));
    e.add("marionette_ws_poses_replaced_total", "counter",
          "Poses a slow client skipped because a newer one replaced them.", labels,
          static_cast<double>(s.poses_replaced));
    e.add("marionette_ws_queue_dropped_total", "counter", "Messages dropped from a full client queue.",
          labels, static_cast<double>(s.queue_dropped));
    e.add("marionette_ws_stalled_closed_total", "counter", "Clients closed because a write stayed blocked.",
          labels, static_cast<double>(s.stalled_closed));
    e.add("marionette_ws_messages_encoded_total", "counter",
          "Stream messages encoded (once for all clients).", labels, static_cast<double>(s.messages_encoded));
    e.add("marionette_ws_writes_total", "counter",
          "Frames written whole, by how: at once on the fan-out thread, or after waiting for a full socket.",
          labels + ",path=\"direct\"", static_cast<double>(s.direct_writes));
    e.add("marionette_ws_writes_total", "counter",
          "Frames written whole, by how: at once on the fan-out thread, or after waiting for a full socket.",
          labels + ",path=\"waited\"", static_cast<double>(s.waited_writes));
    e.add("marionette_ws_poses_coalesced_total", "counter",
          "Poses replaced in the hub's queue by a newer one before the fan-out took them.", labels,
          static_cast<double>(s.poses_coalesced));
    e.add("marionette_ws_fanout_dropped_total", "counter",
          "Messages other than poses dropped from the hub's full queue.", labels,
          static_cast<double>(s.fanout_dropped));
    e.add_histogram("marionette_ws_handoff_seconds",
                    "From a message leaving the pipeline to the hub's fan-out taking it.", labels,
                    s.handoff_seconds);
    e.add_histogram("marionette_ws_fanout_seconds",
                    "Encoding a message once and writing it to every subscribed client.", labels,
                    s.fanout_seconds);
    for (unsigned i = 0; i < ws::client_fault_kinds; ++i)
      e.add("marionette_ws_client_faults_total", "counter",
            "WebSocket clients closed for what they sent, per reason.",
            fmt::format("{},reason=\"{}\"", labels, ws::to_string(static_cast<ws::client_fault>(i))),
            static_cast<double>(s.faults[i]));
  }

  e.add("marionette_http_connections", "gauge", "Open connections (HTTP and WebSocket).", "",
        static_cast<double>(http.connections));
  e.add("marionette_http_accepted_total", "counter", "Connections accepted.", "",
        static_cast<double>(http.accepted));
  e.add("marionette_http_refused_total", "counter", "Connections refused over the connection cap.", "",
        static_cast<double>(http.refused_over_cap));
  e.add("marionette_http_connection_cap", "gauge",
        "Connections served at once: server.max_connections, lowered to fit the descriptor limit.", "",
        static_cast<double>(http.connection_cap));
  e.add("marionette_http_accept_errors_total", "counter", "Failed accepts (such as out of descriptors).", "",
        static_cast<double>(http.accept_errors));
  e.add("marionette_http_requests_total", "counter", "HTTP requests read.", "",
        static_cast<double>(http.requests));
  const std::pair<const char*, uint64_t> classes[] = {{"2xx", http.responses_2xx},
                                                      {"3xx", http.responses_3xx},
                                                      {"4xx", http.responses_4xx},
                                                      {"5xx", http.responses_5xx}};
  for (const auto& [cls, n] : classes)
    e.add("marionette_http_responses_total", "counter", "HTTP responses by status class.",
          fmt::format("class=\"{}\"", cls), static_cast<double>(n));
  e.add_histogram("marionette_http_request_duration_seconds",
                  "From a whole request read to its whole answer written.", "", http.request_seconds);
  e.add("marionette_http_timeouts_total", "counter", "Connections closed for a request that came too slowly.",
        "", static_cast<double>(http.timeouts));
  e.add("marionette_http_bad_requests_total", "counter", "Requests refused as malformed or over a limit.", "",
        static_cast<double>(http.bad_requests));
  for (unsigned i = 0; i < http::request_fault_kinds; ++i)
    e.add("marionette_http_request_faults_total", "counter",
          "HTTP requests refused for how the client sent them, per reason.",
          fmt::format("reason=\"{}\"", http::to_string(static_cast<http::request_fault>(i))),
          static_cast<double>(http.faults[i]));
  return e.render();
}

}  // namespace marionette::daemon
