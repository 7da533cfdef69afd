// Marionette plugin SDK for C++: turns a C++ class into a stage of the C ABI in plugin.h.
//
// A stage is a class derived from marionette::sdk::stage with a static `info` member and a
// constructor (sdk::host_ref, const nlohmann::json& params). Exceptions never leave the SDK:
// every ABI thunk catches them and turns them into a status code with the exception's message.
//
//   class echo final : public sdk::stage {
//    public:
//     static constexpr sdk::stage_info info{"test.echo", MAR_KIND_SINK, "1.0.0", "echoes", "{}",
//                                           MAR_MASK(MAR_MSG_IMU), MAR_MASK(MAR_MSG_IMU)};
//     echo(sdk::host_ref host, const nlohmann::json&) : stage(host) {}
//     mar_status process(const mar_message& m) override { return host().emit(m); }
//   };
//   MARIONETTE_DEFINE_PLUGIN(echo_plugin_entry, "echo-plugin", "1.0.0", echo)
//
// and, in the module's one exported translation unit:
//   MARIONETTE_EXPORT_PLUGIN(echo_plugin_entry)
//
// Static registration (unit tests, no dlopen) uses the function echo_plugin_entry() directly.
#pragma once

#include <marionette/plugin.h>
#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>
#include <marionette/worker.hpp>
#include <marionette/write_behind.hpp>

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace marionette::sdk {

// An error with a status code; thrown by stage code, caught by the SDK's thunks.
class error : public std::runtime_error {
 public:
  error(mar_status code, const std::string& message) : std::runtime_error(message), code_(code) {}
  mar_status code() const noexcept { return code_; }

 private:
  mar_status code_;
};

// Thrown from a stage constructor when its parameters are invalid (beyond what the schema says).
class bad_params : public error {
 public:
  explicit bad_params(const std::string& message) : error(MAR_BAD_PARAMS, message) {}
};

// Thrown from a REST handler: answered as {"error": error, "detail": detail} with status.
class http_error : public std::runtime_error {
 public:
  http_error(int status, std::string error, nlohmann::json detail = nullptr)
      : std::runtime_error(error), status_(status), error_(std::move(error)), detail_(std::move(detail)) {}
  int status() const noexcept { return status_; }
  const std::string& error_text() const noexcept { return error_; }
  const nlohmann::json& detail() const noexcept { return detail_; }

 private:
  int status_;
  std::string error_;
  nlohmann::json detail_;
};

inline void fill_error(mar_error* out, mar_status code, const char* message) noexcept {
  if (out == nullptr) return;
  out->code = code;
  std::snprintf(out->message, sizeof out->message, "%s", message);
}

// Thin, copyable view of the host table given to a stage. Thread tags as in plugin.h.
class host_ref {
 public:
  explicit host_ref(const mar_host* host) noexcept : host_(host) {}

  const mar_host* raw() const noexcept { return host_; }

  void log(mar_log_level level, const std::string& message) const {
    host_->log(host_, level, message.c_str());
  }
  void debug(const std::string& message) const { log(MAR_LOG_DEBUG, message); }
  void info(const std::string& message) const { log(MAR_LOG_INFO, message); }
  void warn(const std::string& message) const { log(MAR_LOG_WARN, message); }
  void error(const std::string& message) const { log(MAR_LOG_ERROR, message); }

  mar_status emit(const mar_message& message) const { return host_->emit(host_, &message); }
  mar_status emit(const mar_imu_sample& s) const { return emit(make(MAR_MSG_IMU, &s)); }
  mar_status emit(const mar_motion_sample& s) const { return emit(make(MAR_MSG_MOTION, &s)); }
  mar_status emit(const mar_gesture_event& e) const { return emit(make(MAR_MSG_GESTURE, &e)); }
  mar_status emit(const mar_pose_frame& f) const { return emit(make(MAR_MSG_POSE, &f)); }

  double now() const { return host_->now(host_); }
  void count(const char* name, const char* reason = nullptr, uint64_t delta = 1) const {
    host_->count(host_, name, reason, delta);
  }
  void gauge(const char* name, double value) const { host_->gauge(host_, name, value); }
  // Makes counters known before their first increment, so /metrics has them at 0 from the start
  // (a Prometheus rate() needs the series before it moves). No reasons: the counter alone.
  void declare(const char* name, std::initializer_list<const char*> reasons = {}) const {
    if (reasons.size() == 0) count(name, nullptr, 0);
    for (const char* reason : reasons) count(name, reason, 0);
  }
  // See mar_host.health; a host older than ABI 1.1 has no health entry and is not told.
  void health(mar_health state, const std::string& reason = {}) const {
    if (host_->struct_size >= offsetof(mar_host, health) + sizeof host_->health && host_->health)
      host_->health(host_, state, reason.c_str());
  }
  void degraded(const std::string& reason) const { health(MAR_HEALTH_DEGRADED, reason); }
  void healthy() const { health(MAR_HEALTH_OK); }
  // See mar_host.save_params: throws sdk::error (MAR_BAD_PARAMS or MAR_ERROR) when the host
  // refuses or cannot keep the patch, or is older than ABI 1.3.
  void save_params(const nlohmann::json& patch) const {
    if (host_->struct_size < offsetof(mar_host, save_params) + sizeof host_->save_params ||
        !host_->save_params)
      throw sdk::error(MAR_ERROR, "this host cannot keep params (it is older than ABI 1.3)");
    mar_error e{};
    const std::string text = patch.dump();
    if (const mar_status s = host_->save_params(host_, text.c_str(), &e); s != MAR_OK) {
      e.message[sizeof e.message - 1] = 0;
      throw sdk::error(s, e.message[0] ? e.message : "the host did not keep the params");
    }
  }

  // See mar_host.save_params_async (ABI 1.4): checks the patch now (throws sdk::error with
  // MAR_BAD_PARAMS naming the field) and writes it on the host's writer thread. done(MAR_OK, "")
  // once it is durable, or done(MAR_ERROR, "<file>: <reason>"), runs on the pipeline thread, so
  // a stage may undo there what it could not keep. Inside a REST handler the reply waits for it
  // (a 500 naming the file when the save failed), as for a write_behind write. A host older than
  // 1.4 keeps the patch with save_params before this returns and runs done at once.
  write_ticket_ptr save_params_async(const nlohmann::json& patch,
                                     std::function<void(mar_status, const std::string&)> done) const {
    auto ticket = std::make_shared<write_ticket>();
    const auto keep = [&ticket] {
      if (detail::handler_tickets) detail::handler_tickets->push_back(ticket);
      return ticket;
    };
    const auto settle = [ticket](mar_status status, const std::string& why) {
      const write_failure failure{why, why};
      ticket->settle(status == MAR_OK ? nullptr : &failure);
    };
    if (!has(offsetof(mar_host, save_params_async), host_->save_params_async)) {
      mar_status status = MAR_OK;
      std::string why;
      try {
        save_params(patch);
      } catch (const sdk::error& e) {
        if (e.code() == MAR_BAD_PARAMS) throw;
        status = e.code();
        why = e.what();
      }
      done(status, why);
      settle(status, why);
      return keep();
    }
    using callback = std::function<void(mar_status, const std::string&)>;
    const host_ref self = *this;
    auto* held =
        new callback([self, done = std::move(done), settle](mar_status status, const std::string& why) {
          auto finish = [done, settle, status, why] {
            try {
              done(status, why);
            } catch (...) {
            }
            settle(status, why);
          };
          if (!self.post(finish)) finish();  // the pipeline thread has stopped: nothing else runs
        });
    mar_error e{};
    const std::string text = patch.dump();
    const mar_status s = host_->save_params_async(
        host_, text.c_str(),
        [](void* data, mar_status status, const char* message) {
          std::unique_ptr<callback> fn(static_cast<callback*>(data));
          try {
            (*fn)(status, message ? message : "");
          } catch (...) {
          }
        },
        held, &e);
    if (s != MAR_OK) {
      delete held;
      e.message[sizeof e.message - 1] = 0;
      const std::string why = e.message[0] ? e.message : "the host did not keep the params";
      throw sdk::error(s, why);
    }
    return keep();
  }

  // Whether the host can answer a REST request later and run work on the pipeline thread (ABI 1.4).
  bool defers_responses() const {
    return has(offsetof(mar_host, defer_response), host_->defer_response) &&
           has(offsetof(mar_host, post), host_->post);
  }
  // See mar_host.defer_response; nullptr when the host cannot (older than 1.4, or refused).
  const mar_http_responder* defer_response(const mar_http_responder* responder) const {
    if (!has(offsetof(mar_host, defer_response), host_->defer_response)) return nullptr;
    return host_->defer_response(host_, responder);
  }
  // See mar_host.post: runs fn on the pipeline thread; false (fn not run) when the pipeline is not
  // running or the host is older than ABI 1.4. [any-thread]
  bool post(std::function<void()> fn) const {
    if (!has(offsetof(mar_host, post), host_->post)) return false;
    auto* held = new std::function<void()>(std::move(fn));
    const mar_status s = host_->post(
        host_,
        [](void* data) {
          std::unique_ptr<std::function<void()>> f(static_cast<std::function<void()>*>(data));
          try {
            (*f)();
          } catch (...) {
          }
        },
        held);
    if (s == MAR_OK) return true;
    delete held;
    return false;
  }

  template <class Extension>
  const Extension* peer(const char* ext_id, mar_stage** peer_stage = nullptr) const {
    return static_cast<const Extension*>(host_->peer_extension(host_, ext_id, peer_stage));
  }

  std::string data_dir() const { return host_->data_dir ? host_->data_dir : ""; }
  std::string stage_id() const { return host_->stage_id ? host_->stage_id : ""; }
  std::string pipeline_name() const { return host_->pipeline_name ? host_->pipeline_name : ""; }

 private:
  static mar_message make(mar_message_type type, const void* data) {
    mar_message m{};
    m.type = type;
    m.as.any = data;
    return m;
  }
  // Whether the host's table has the appended field at `offset` (of the size of `field`), set.
  template <class Field>
  bool has(std::size_t offset, const Field& field) const {
    return host_->struct_size >= offset + sizeof field && field != nullptr;
  }
  const mar_host* host_;
};

// Static description of a stage type; see mar_stage_descriptor.
struct stage_info {
  const char* id;
  mar_stage_kind kind;
  const char* version;
  const char* description;
  const char* params_schema;
  uint32_t accepts;
  uint32_t emits;
};

// A REST request as a stage sees it, with route parameters by name.
struct http_request {
  std::string_view method;
  std::string_view target;
  std::string_view body;
  std::string_view content_type;
  std::vector<std::pair<std::string_view, std::string_view>> params;

  std::string_view param(std::string_view name) const {
    for (const auto& [key, value] : params)
      if (key == name) return value;
    return {};
  }
  // The body as JSON, nested at most json_max_depth deep; a parse failure is a 400 with the
  // parser's reason (bytes it quotes that are not printable ASCII become '?').
  nlohmann::json json() const {
    try {
      return parse_json(body);
    } catch (const json_too_deep& e) {
      throw http_error(400, "JSON nested too deeply", e.what());
    } catch (const nlohmann::json::exception& e) {  // parse_error; out_of_range for 1e400
      std::string why = e.what();
      for (char& c : why)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
      throw http_error(400, "invalid JSON", why);
    }
  }
  // json(), which must be an object.
  nlohmann::json json_object() const {
    nlohmann::json value = json();
    if (!value.is_object()) throw http_error(400, "body must be a JSON object");
    return value;
  }
};

struct http_response {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;

  static http_response json(const nlohmann::json& value, int status = 200) {
    // Invalid UTF-8 (e.g. quoted from a bad request body) is replaced, never thrown.
    return {status, "application/json", value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)};
  }
  static http_response error(int status, const std::string& error, const nlohmann::json& detail = nullptr) {
    return {status, "application/json",
            nlohmann::json{{"error", error}, {"detail", detail}}.dump(
                -1, ' ', false, nlohmann::json::error_handler_t::replace)};
  }
};

// The REST resources one stage serves (the marionette.rest/1 extension), built in the stage's
// constructor with add() and handed out by the SDK. [pipeline-thread] for the handlers.
class rest_service {
 public:
  using handler = std::function<http_response(const http_request&)>;

  // `consumes`: the media type a request body must have ("" = any); others get a 415 from the
  // host. By default POST, PUT and PATCH bodies are JSON ("application/json"), other methods'
  // any: a route that takes another body (BVH text, say) says so.
  void add(std::string method, std::string pattern, bool mutating, handler fn,
           std::optional<std::string> consumes = std::nullopt) {
    if (!consumes)
      consumes = method == "POST" || method == "PUT" || method == "PATCH" ? "application/json" : "";
    entries_.push_back(
        {std::move(method), std::move(pattern), mutating, std::move(fn), {}, std::move(*consumes), {}});
    publish_routes();
  }
  // A route whose costly part needs none of the stage's state, such as reading a large body and
  // training what it holds: `prepare` runs on the stage's worker thread (stage::worker()) and
  // returns what is left to do on the pipeline thread with its result, which answers. Its
  // http_error is the answer. With a host older than ABI 1.4 both run inside handle().
  using prepared_handler = std::function<std::function<http_response()>(const http_request&)>;
  void add_prepared(std::string method, std::string pattern, bool mutating, prepared_handler prepare,
                    std::optional<std::string> consumes = std::nullopt) {
    add(std::move(method), std::move(pattern), mutating, nullptr, std::move(consumes));
    entries_.back().prepare = std::move(prepare);
  }
  // A route whose costly part needs a snapshot of the stage's state, such as retraining a class
  // with one more example: `snapshot` runs on the pipeline thread and takes what the work needs,
  // the step it returns runs on the worker thread, and the step that returns runs on the pipeline
  // thread again and answers (after checking that what it computed from is still current). An
  // http_error of any step is the answer. With a host older than ABI 1.4 all three run inside
  // handle().
  using computed_step = std::function<std::function<http_response()>()>;
  using staged_handler = std::function<computed_step(const http_request&)>;
  void add_staged(std::string method, std::string pattern, bool mutating, staged_handler snapshot,
                  std::optional<std::string> consumes = std::nullopt) {
    add(std::move(method), std::move(pattern), mutating, nullptr, std::move(consumes));
    entries_.back().staged = std::move(snapshot);
  }
  bool staged(uint32_t route) const { return route < entries_.size() && entries_[route].staged; }
  // The route's snapshot, on the pipeline thread: the step for the worker. Throws what it throws.
  computed_step snapshot(uint32_t route, const http_request& request) const {
    return entries_[route].staged(request);
  }
  bool prepared(uint32_t route) const { return route < entries_.size() && entries_[route].prepare; }
  // The route's preparation, on the calling thread: what is left to run on the pipeline thread.
  // Throws what prepare throws.
  std::function<http_response()> prepare(uint32_t route, const http_request& request) const {
    return entries_[route].prepare(request);
  }

 private:
  void publish_routes() {
    routes_.clear();
    for (const auto& e : entries_)
      routes_.push_back({e.method.c_str(), e.pattern.c_str(), e.mutating ? 1 : 0, e.consumes.c_str()});
    extension_.route_count = static_cast<uint32_t>(routes_.size());
    extension_.routes = routes_.data();
  }

 public:
  // Describes the routes of `pattern` for the daemon's OpenAPI document: a Path Item Object, e.g.
  // {{"get", {{"summary", "..."}, {"responses", {{"200", {{"description", "..."}}}}}}}}.
  void document(const std::string& pattern, nlohmann::json path_item) {
    openapi_[pattern] = std::move(path_item);
    openapi_text_ = openapi_.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  bool empty() const { return entries_.empty(); }
  bool documented() const { return !openapi_.empty(); }
  const mar_openapi_extension* openapi_extension(const char* (*paths)(const mar_stage*)) {
    openapi_ext_.paths = paths;
    return &openapi_ext_;
  }
  const char* openapi_text() const { return openapi_text_.c_str(); }
  const mar_rest_extension* extension(void (*handle)(mar_stage*, uint32_t, const mar_http_request*,
                                                     const mar_http_responder*)) {
    extension_.handle = handle;
    return &extension_;
  }

  // Runs the handler of route; never throws. A failure that is not the client's is logged in
  // full through `host` and answered without the details a web page should not learn (paths).
  // The writes the handler queued on a write_behind go into `tickets` (when given), for the reply
  // to wait for.
  http_response dispatch(uint32_t route, const mar_http_request& raw, const host_ref& host,
                         std::vector<write_ticket_ptr>* tickets = nullptr) const noexcept {
    if (route >= entries_.size()) return http_response::error(404, "no such route");
    const http_request request = view_of(raw);
    const entry& e = entries_[route];
    if (e.prepare)  // here, with a host that cannot answer later
      return run(raw, host, tickets, [&] { return e.prepare(request)(); });
    if (e.staged) return run(raw, host, tickets, [&] { return e.staged(request)()(); });
    return run(raw, host, tickets, [&] { return e.fn(request); });
  }
  static http_request view_of(const mar_http_request& raw) {
    http_request request{raw.method, raw.target, {raw.body, raw.body_size}, raw.content_type, {}};
    for (uint32_t i = 0; i < raw.param_count; ++i)
      request.params.emplace_back(raw.param_names[i], raw.param_values[i]);
    return request;
  }
  // Runs fn as a handler: never throws; what it throws becomes the answer.
  template <class Fn>
  static http_response run(const mar_http_request& raw, const host_ref& host,
                           std::vector<write_ticket_ptr>* tickets, Fn&& fn) noexcept {
    detail::handler_tickets_scope scope(tickets);
    try {
      return fn();
    } catch (const http_error& e) {
      return http_response::error(e.status(), e.error_text(), e.detail());
    } catch (const storage_error& e) {
      log_failure(host, raw, e.what());
      return http_response::error(500, "cannot save", e.public_message());
    } catch (const std::exception& e) {
      log_failure(host, raw, e.what());
      return http_response::error(500, "internal error", "the daemon's log has the details");
    } catch (...) {
      log_failure(host, raw, "unknown exception");
      return http_response::error(500, "internal error", "the daemon's log has the details");
    }
  }

 private:
  struct entry {
    std::string method, pattern;
    bool mutating;
    handler fn;
    prepared_handler prepare;  // add_prepared's routes
    std::string consumes;
    staged_handler staged;  // add_staged's routes
  };
  static void log_failure(const host_ref& host, const mar_http_request& raw, const char* what) noexcept {
    try {
      std::string line = raw.method;
      line += ' ';
      line += raw.target;
      line += ": ";
      line += what;
      host.error(line);
    } catch (...) {
    }
  }

  std::vector<entry> entries_;
  std::vector<mar_rest_route> routes_;
  mar_rest_extension extension_{};
  nlohmann::json openapi_ = nlohmann::json::object();
  std::string openapi_text_;
  mar_openapi_extension openapi_ext_{};
};

// Base class of C++ stages. Override what the stage does; the defaults do nothing.
class stage {
 public:
  explicit stage(host_ref host) : host_(host) {}
  virtual ~stage() = default;
  stage(const stage&) = delete;
  stage& operator=(const stage&) = delete;

  virtual void start() {}                                            // [main-thread]
  virtual mar_status process(const mar_message&) { return MAR_OK; }  // [pipeline-thread]
  virtual void tick(double /*now*/) {}                               // [pipeline-thread]
  virtual double tick_interval() const { return 0.0; }               // read once after creation
  virtual void stop() {}                                             // [main-thread]
  // Extensions other than marionette.rest/1 (which the SDK serves from rest()).
  virtual const void* extension(std::string_view /*id*/) const { return nullptr; }  // [any-thread]

  host_ref host() const { return host_; }
  rest_service& rest() { return rest_; }
  // The stage's writer of durable files (write_behind.hpp), made at the first call: a thread of its
  // own with a host of ABI 1.4 or later (a REST reply then waits for the writes its handler
  // queued, and a failure's revert runs on the pipeline thread), inline with an older one. The
  // SDK drains it after stop() and before the stage is destroyed, so every write queued is done.
  write_behind& writer() {
    if (!writer_) {
      const host_ref h = host_;
      writer_ = h.defers_responses() ? std::make_unique<write_behind>(
                                           [h](std::function<void()> fn) { return h.post(std::move(fn)); })
                                     : std::make_unique<write_behind>();
    }
    return *writer_;
  }
  // The stage's worker thread (worker.hpp), made at the first call: where a prepared REST
  // route's costly part runs. The SDK drains it after stop() and before the stage is destroyed.
  worker_thread& worker() {
    std::call_once(worker_made_, [this] { worker_ = std::make_unique<worker_thread>(); });
    return *worker_;
  }
  // Finishes the worker's jobs, then waits for every write queued and stops the writer (the SDK
  // calls it). [main-thread]
  void drain_writes() {
    if (worker_) worker_->drain();
    {
      // What the worker handed to the pipeline thread runs before the stage goes.
      std::unique_lock lock(applies_mutex_);
      applies_done_.wait(lock, [this] { return applies_pending_ == 0; });
    }
    if (writer_) writer_->drain();
  }
  // A prepared route's last part, handed to the pipeline thread: counted until it has run.
  void apply_handed_on() {
    std::lock_guard lock(applies_mutex_);
    ++applies_pending_;
  }
  void apply_finished() {
    {
      std::lock_guard lock(applies_mutex_);
      --applies_pending_;
    }
    applies_done_.notify_all();
  }

 private:
  host_ref host_;
  rest_service rest_;
  std::once_flag worker_made_;
  std::mutex applies_mutex_;
  std::condition_variable applies_done_;
  int applies_pending_ = 0;
  std::unique_ptr<worker_thread> worker_;
  std::unique_ptr<write_behind> writer_;
};

namespace detail {

// Owns one C++ stage and the mar_stage the host sees.
struct stage_box {
  mar_stage abi{};
  std::unique_ptr<stage> object;
  uint64_t tick_failures = 0;
};

inline stage_box* box_of(const mar_stage* s) { return static_cast<stage_box*>(s->impl); }

template <class Fn>
mar_status guarded(mar_error* error, Fn&& fn) noexcept {
  try {
    return fn();
  } catch (const sdk::error& e) {
    fill_error(error, e.code(), e.what());
    return e.code();
  } catch (const std::exception& e) {
    fill_error(error, MAR_ERROR, e.what());
    return MAR_ERROR;
  } catch (...) {
    fill_error(error, MAR_ERROR, "unknown exception");
    return MAR_ERROR;
  }
}

// The reply to a request whose handler queued durable writes: sent once every one is done, as the
// handler's response when all are durable, or a 500 naming the file and the reason.
struct pending_reply {
  explicit pending_reply(host_ref h) : host(h) {}
  const mar_http_responder* responder = nullptr;
  http_response response;
  host_ref host;
  std::string request_line;
  std::mutex mutex;
  std::size_t waiting = 0;
  std::optional<write_failure> failure;

  void done(const write_failure* f) {
    {
      std::lock_guard lock(mutex);
      if (f && !failure) failure = *f;
      if (--waiting > 0) return;
    }
    if (failure) {
      try {
        host.error(request_line + ": " + failure->message);
      } catch (...) {
      }
      response = http_response::error(500, "cannot save", failure->public_message);
    }
    responder->respond(responder->context, response.status, response.content_type.c_str(),
                       response.body.data(), response.body.size());
  }
};

// A request copied out of handle(), for a prepared route's worker: the host's strings live only
// during the call.
struct owned_request {
  std::string method, target, body, content_type;
  std::vector<std::string> names, values;
  std::vector<const char*> name_ptrs, value_ptrs;
  mar_http_request raw{};

  explicit owned_request(const mar_http_request& r)
      : method(r.method), target(r.target), body(r.body, r.body_size), content_type(r.content_type) {
    for (uint32_t i = 0; i < r.param_count; ++i) {
      names.emplace_back(r.param_names[i]);
      values.emplace_back(r.param_values[i]);
    }
    for (uint32_t i = 0; i < r.param_count; ++i) {
      name_ptrs.push_back(names[i].c_str());
      value_ptrs.push_back(values[i].c_str());
    }
    raw = {method.c_str(),       target.c_str(), body.data(),      body.size(),
           content_type.c_str(), r.param_count,  name_ptrs.data(), value_ptrs.data()};
  }
  owned_request(const owned_request&) = delete;
  owned_request& operator=(const owned_request&) = delete;
};

inline void respond_now(const mar_http_responder* responder, const http_response& r) {
  responder->respond(responder->context, r.status, r.content_type.c_str(), r.body.data(), r.body.size());
}

inline void answer_after_writes(stage& object, const mar_http_request& request,
                                const mar_http_responder* responder, http_response r,
                                std::vector<write_ticket_ptr> tickets, bool deferred);

// [worker thread] Runs a route's last step on the pipeline thread and answers `later` once its
// writes are durable; counted by the stage until it has run (a stopped pipeline: 503).
inline void hand_on(stage& object, std::shared_ptr<owned_request> owned, const mar_http_responder* later,
                    std::function<http_response()> apply) {
  const host_ref host = object.host();
  object.apply_handed_on();
  const bool posted = host.post([&object, owned, later, host, apply = std::move(apply)] {
    std::vector<write_ticket_ptr> tickets;
    http_response r = rest_service::run(owned->raw, host, &tickets, apply);
    answer_after_writes(object, owned->raw, later, std::move(r), std::move(tickets), true);
    object.apply_finished();
  });
  if (!posted) {
    object.apply_finished();
    respond_now(later, http_response::error(503, "stopping", "the pipeline has stopped"));
  }
}

// A prepared route: prepare on the worker, then the rest on the pipeline thread, answered later.
inline bool handle_prepared(stage& object, uint32_t route, const mar_http_request* request,
                            const mar_http_responder* responder) {
  const host_ref host = object.host();
  if (!object.rest().prepared(route) || !host.defers_responses()) return false;
  const mar_http_responder* later = host.defer_response(responder);
  if (!later) return false;
  auto owned = std::make_shared<owned_request>(*request);
  object.worker().run([&object, route, owned, later, host] {
    std::function<http_response()> apply;
    const http_response refused = rest_service::run(owned->raw, host, nullptr, [&] {
      apply = object.rest().prepare(route, rest_service::view_of(owned->raw));
      return http_response{};
    });
    if (!apply) return respond_now(later, refused);
    hand_on(object, owned, later, std::move(apply));
  });
  return true;
}

// A staged route: the snapshot here (pipeline thread), the work on the worker, the rest on the
// pipeline thread again, answered later.
inline bool handle_staged(stage& object, uint32_t route, const mar_http_request* request,
                          const mar_http_responder* responder) {
  const host_ref host = object.host();
  if (!object.rest().staged(route) || !host.defers_responses()) return false;
  rest_service::computed_step compute;
  const http_response refused = rest_service::run(*request, host, nullptr, [&] {
    compute = object.rest().snapshot(route, rest_service::view_of(*request));
    return http_response{};
  });
  if (!compute) {
    respond_now(responder, refused);
    return true;
  }
  const mar_http_responder* later = host.defer_response(responder);
  if (!later) return false;  // dispatch() runs it all here, from the snapshot again
  auto owned = std::make_shared<owned_request>(*request);
  object.worker().run([&object, owned, later, host, compute = std::move(compute)] {
    std::function<http_response()> apply;
    const http_response failed = rest_service::run(owned->raw, host, nullptr, [&] {
      apply = compute();
      return http_response{};
    });
    if (!apply) return respond_now(later, failed);
    hand_on(object, owned, later, std::move(apply));
  });
  return true;
}

// Answers r once the writes its handler queued are durable (a 500 naming the file when one failed).
inline void answer_after_writes(stage& object, const mar_http_request& request,
                                const mar_http_responder* responder, http_response r,
                                std::vector<write_ticket_ptr> tickets, bool deferred) {
  std::erase_if(tickets, [](const write_ticket_ptr& t) { return t->done() && !t->wait(); });
  if (!tickets.empty()) {
    const mar_http_responder* later = deferred ? responder : object.host().defer_response(responder);
    if (!later) {
      // A host that refuses to defer: the reply waits here (the reverts of a failure run here too).
      for (const auto& t : tickets)
        if (auto f = object.writer().wait_here(t)) {
          object.host().error(std::string(request.method) + " " + request.target + ": " + f->message);
          r = http_response::error(500, "cannot save", f->public_message);
        }
    } else {
      auto reply = std::make_shared<pending_reply>(object.host());
      reply->responder = later;
      reply->response = std::move(r);
      reply->request_line = std::string(request.method) + " " + request.target;
      reply->waiting = tickets.size();
      for (const auto& t : tickets) t->then([reply](const write_failure* f) { reply->done(f); });
      return;
    }
  }
  respond_now(responder, r);
}

inline void rest_handle(mar_stage* s, uint32_t route, const mar_http_request* request,
                        const mar_http_responder* responder) {
  stage& object = *box_of(s)->object;
  if (handle_prepared(object, route, request, responder)) return;
  if (handle_staged(object, route, request, responder)) return;
  std::vector<write_ticket_ptr> tickets;
  http_response r = object.rest().dispatch(route, *request, object.host(), &tickets);
  answer_after_writes(object, *request, responder, std::move(r), std::move(tickets), false);
}

inline mar_status start_thunk(mar_stage* s, mar_error* e) {
  return guarded(e, [&] {
    box_of(s)->object->start();
    return MAR_OK;
  });
}
inline mar_status process_thunk(mar_stage* s, const mar_message* m, mar_error* e) {
  return guarded(e, [&] { return box_of(s)->object->process(*m); });
}
// tick() and stop() have no status to return: what they throw is counted (errors.tick,
// errors.stop) and logged, a failing tick the first time and then once per thousand.
inline void tick_thunk(mar_stage* s, double now) {
  mar_error error{};
  stage_box& box = *box_of(s);
  if (guarded(&error, [&] {
        box.object->tick(now);
        return MAR_OK;
      }) == MAR_OK)
    return;
  const host_ref host = box.object->host();
  host.count("errors", "tick");
  if (box.tick_failures++ % 1000 == 0)
    host.error("tick failed (" + std::to_string(box.tick_failures) + " so far): " + error.message);
}
inline void stop_thunk(mar_stage* s) {
  mar_error error{};
  stage& object = *box_of(s)->object;
  const mar_status stopped = guarded(&error, [&] {
    object.stop();
    return MAR_OK;
  });
  object.drain_writes();  // what stop() queued too: no acknowledged write is lost
  if (stopped == MAR_OK) return;
  object.host().count("errors", "stop");
  object.host().error(std::string("stop failed: ") + error.message);
}
inline void destroy_thunk(mar_stage* s) {
  box_of(s)->object->drain_writes();  // before the stage's state, which a revert touches, goes
  delete box_of(s);
}
inline const char* openapi_paths_thunk(const mar_stage* s) {
  return box_of(s)->object->rest().openapi_text();
}
inline const void* extension_thunk(const mar_stage* s, const char* id) {
  stage& object = *box_of(s)->object;
  if (std::strcmp(id, MARIONETTE_EXT_REST) == 0)
    return object.rest().empty() ? nullptr : object.rest().extension(&rest_handle);
  if (std::strcmp(id, MARIONETTE_EXT_OPENAPI) == 0)
    return object.rest().documented() ? object.rest().openapi_extension(&openapi_paths_thunk) : nullptr;
  try {
    return object.extension(id);
  } catch (...) {
    return nullptr;
  }
}

template <class T>
mar_stage* create(const mar_host* host, const char* params_json, mar_error* error) noexcept {
  auto box = std::make_unique<stage_box>();
  const mar_status status = guarded(error, [&] {
    nlohmann::json params = nlohmann::json::parse(params_json ? params_json : "{}");
    try {
      box->object = std::make_unique<T>(host_ref(host), params);
    } catch (const nlohmann::json::type_error& e) {
      // A param read as the wrong type (params.at("x").get<int>() on a string): a bad param.
      throw bad_params(e.what());
    }
    return MAR_OK;
  });
  if (status != MAR_OK) return nullptr;
  mar_stage& abi = box->abi;
  abi.struct_size = sizeof(mar_stage);
  abi.impl = box.get();
  abi.start = &start_thunk;
  abi.process = &process_thunk;
  abi.tick = &tick_thunk;
  abi.tick_interval = box->object->tick_interval();
  abi.stop = &stop_thunk;
  abi.destroy = &destroy_thunk;
  abi.get_extension = &extension_thunk;
  return &box.release()->abi;
}

template <class T>
constexpr mar_stage_descriptor describe() {
  return {sizeof(mar_stage_descriptor), T::info.id,      T::info.kind, T::info.version, T::info.description,
          T::info.params_schema,        T::info.accepts, T::info.emits};
}

template <class... Stages>
struct factory {
  using creator = mar_stage* (*)(const mar_host*, const char*, mar_error*) noexcept;
  static inline const mar_stage_descriptor descriptors[] = {describe<Stages>()...};
  static inline const creator creators[] = {&create<Stages>...};

  static uint32_t count(const mar_stage_factory*) { return sizeof...(Stages); }
  static const mar_stage_descriptor* descriptor(const mar_stage_factory*, uint32_t index) {
    return index < sizeof...(Stages) ? &descriptors[index] : nullptr;
  }
  static mar_stage* make(const mar_stage_factory*, uint32_t index, const mar_host* host, const char* params,
                         mar_error* error) {
    if (index >= sizeof...(Stages)) {
      fill_error(error, MAR_ERROR, "no such stage index");
      return nullptr;
    }
    return creators[index](host, params, error);
  }
  static inline const mar_stage_factory table{sizeof(mar_stage_factory), &count, &descriptor, &make};

  static const void* get(const char* id) {
    return std::strcmp(id, MARIONETTE_STAGE_FACTORY_ID) == 0 ? &table : nullptr;
  }
};

inline int init_noop(const char*) { return 1; }
inline void deinit_noop() {}

}  // namespace detail

template <class... Stages>
mar_plugin_entry make_entry(const char* name, const char* version) {
  return {{MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR},
          sizeof(mar_plugin_entry),
          name,
          version,
          &detail::init_noop,
          &detail::deinit_noop,
          &detail::factory<Stages...>::get};
}

}  // namespace marionette::sdk

// Defines `const mar_plugin_entry* FUNC()` returning the entry for the listed stage classes.
#define MARIONETTE_DEFINE_PLUGIN(FUNC, NAME, VERSION, ...)                                           \
  const mar_plugin_entry* FUNC() {                                                                   \
    static const mar_plugin_entry entry = ::marionette::sdk::make_entry<__VA_ARGS__>(NAME, VERSION); \
    return &entry;                                                                                   \
  }

// Exports the module's entry symbol from the entry returned by FUNC (one per module).
#define MARIONETTE_EXPORT_PLUGIN(FUNC) \
  extern "C" MARIONETTE_EXPORT const mar_plugin_entry marionette_plugin_entry = *FUNC();
