// Fuzzes the template REST bodies of the recognizer.dtw stage, driven through the plugin ABI as
// the daemon drives it. The first byte picks the route (POST /api/templates, PUT or POST examples
// of an existing class); the rest is the body. Invariants: a refused body leaves the exported set
// exactly as it was; after an accepted one, the exported set imported into a fresh stage exports
// the same set again.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "recognizer_stage.hpp"

using namespace marionette::recognizer;

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

// A host with no data dir (nothing is written to disk); events and metrics go nowhere.
struct quiet_host {
  mar_host table{};
  quiet_host() {
    table.struct_size = sizeof(mar_host);
    table.host_data = this;
    table.log = [](const mar_host*, mar_log_level, const char*) {};
    table.emit = [](const mar_host*, const mar_message*) { return MAR_OK; };
    table.now = [](const mar_host*) { return 0.0; };
    table.count = [](const mar_host*, const char*, const char*, uint64_t) {};
    table.gauge = [](const mar_host*, const char*, double) {};
    table.peer_extension = [](const mar_host*, const char*, mar_stage**) -> const void* { return nullptr; };
    table.data_dir = "";
    table.stage_id = "recognizer";
    table.pipeline_name = "fuzz";
  }
};

struct response {
  int status = 0;
  std::string body;
};

class stage_under_test {
 public:
  explicit stage_under_test(quiet_host& host) {
    const auto* entry = recognizer_plugin_entry();
    factory_ = static_cast<const mar_stage_factory*>(entry->get_factory(MARIONETTE_STAGE_FACTORY_ID));
    mar_error error{};
    stage_ = factory_->create(factory_, 0, &host.table, "{}", &error);
    require(stage_ != nullptr);
    rest_ = static_cast<const mar_rest_extension*>(stage_->get_extension(stage_, MARIONETTE_EXT_REST));
    require(rest_ != nullptr);
  }
  ~stage_under_test() {
    stage_->stop(stage_);
    stage_->destroy(stage_);
  }
  stage_under_test(const stage_under_test&) = delete;
  stage_under_test& operator=(const stage_under_test&) = delete;

  response request(const std::string& method, const std::string& pattern, const std::string& target,
                   const std::string& body, const std::string& name = "") {
    uint32_t route = rest_->route_count;
    for (uint32_t i = 0; i < rest_->route_count; ++i)
      if (method == rest_->routes[i].method && pattern == rest_->routes[i].pattern) route = i;
    require(route < rest_->route_count);
    const char* names[] = {"name"};
    const char* values[] = {name.c_str()};
    mar_http_request r{method.c_str(),     target.c_str(),         body.data(), body.size(),
                       "application/json", name.empty() ? 0u : 1u, names,       values};
    response out;
    mar_http_responder responder{&out, [](void* ctx, int status, const char*, const char* b, size_t n) {
                                   auto* o = static_cast<response*>(ctx);
                                   o->status = status;
                                   o->body.assign(b, n);
                                 }};
    rest_->handle(stage_, route, &r, &responder);
    require(out.status != 0);
    return out;
  }
  std::string exported() {
    const response r = request("GET", "/api/templates", "/api/templates?export=1", "");
    require(r.status == 200);
    return r.body;
  }

 private:
  const mar_stage_factory* factory_ = nullptr;
  mar_stage* stage_ = nullptr;
  const mar_rest_extension* rest_ = nullptr;
};

// One class named "seed" with two featurised examples, 9 dims wide (the stage's default features).
std::string seed_body() {
  nlohmann::json examples = nlohmann::json::array();
  for (int e = 0; e < 2; ++e) {
    nlohmann::json rows = nlohmann::json::array();
    for (int i = 0; i < 6; ++i) {
      nlohmann::json row = nlohmann::json::array();
      for (int d = 0; d < 9; ++d) row.push_back(0.1 * (i + d) + 0.05 * e);
      rows.push_back(row);
    }
    examples.push_back({{"features", rows}});
  }
  return nlohmann::json{{"name", "seed"}, {"examples", examples}}.dump();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string body(reinterpret_cast<const char*>(data) + 1, size - 1);
  quiet_host host;
  stage_under_test stage(host);
  require(stage.request("POST", "/api/templates", "/api/templates", seed_body()).status == 201);
  const std::string before = stage.exported();

  response r;
  switch (data[0] % 3) {
    case 0:
      r = stage.request("POST", "/api/templates", "/api/templates", body);
      break;
    case 1:
      r = stage.request("PUT", "/api/templates/{name}", "/api/templates/seed", body, "seed");
      break;
    default:
      r = stage.request("POST", "/api/templates/{name}/examples", "/api/templates/seed/examples", body,
                        "seed");
      break;
  }
  require(nlohmann::json::accept(r.body));
  const std::string after = stage.exported();
  if (r.status >= 400) {
    require(after == before);
    return 0;
  }
  require(r.status == 200 || r.status == 201);
  // Round trip: the exported set, imported into a fresh stage, exports as itself.
  nlohmann::json set = nlohmann::json::parse(after);
  set["replace"] = true;
  quiet_host host2;
  stage_under_test fresh(host2);
  require(fresh.request("POST", "/api/templates", "/api/templates", set.dump()).status == 201);
  require(fresh.exported() == after);
  return 0;
}
