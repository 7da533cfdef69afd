// Test helpers: a tiny mar_host that collects emitted samples and counters under a mutex, a
// stage handle created through the plugin's factory (static registration), and a receiver that
// collects parser output.
#pragma once

#include "sensor/plugin.hpp"
#include "sensor/sample_checker.hpp"

#include <marionette/sdk.hpp>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace marionette::sensor::testing {

// Collects what a parser produces, counted per drop reason.
class collecting_receiver final : public sample_receiver {
 public:
  void on_sample(const mar_imu_sample& s) override { samples.push_back(s); }
  void on_drop(drop_reason r) override { ++drops[to_string(r)]; }
  void on_sequence_gap(uint64_t missing) override {
    ++gaps;
    this->missing += missing;
  }
  void on_garbage(uint64_t bytes) override { garbage += bytes; }

  uint64_t drops_total() const {
    uint64_t n = 0;
    for (const auto& [k, v] : drops) n += v;
    return n;
  }

  std::vector<mar_imu_sample> samples;
  std::map<std::string, uint64_t> drops;
  uint64_t gaps = 0, missing = 0, garbage = 0;
};

// A host for one stage. emit copies IMU samples; count/gauge record values. Thread-safe.
class test_host {
 public:
  explicit test_host(std::string data_dir = "") : data_dir_(std::move(data_dir)) {
    host_.struct_size = sizeof(mar_host);
    host_.host_data = this;
    host_.log = [](const mar_host* h, mar_log_level, const char* message) { self(h)->add_log(message); };
    host_.emit = [](const mar_host* h, const mar_message* m) { return self(h)->on_emit(m); };
    host_.now = [](const mar_host*) {
      return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    };
    host_.count = [](const mar_host* h, const char* name, const char* reason, uint64_t delta) {
      self(h)->add_count(name, reason, delta);
    };
    host_.gauge = [](const mar_host* h, const char* name, double value) { self(h)->set_gauge(name, value); };
    host_.peer_extension = [](const mar_host*, const char*, mar_stage**) -> const void* { return nullptr; };
    host_.data_dir = data_dir_.c_str();
    host_.stage_id = "sensor";
    host_.pipeline_name = "test";
  }

  const mar_host* raw() const { return &host_; }

  std::vector<mar_imu_sample> samples() const {
    std::lock_guard lock(mutex_);
    return samples_;
  }
  std::size_t sample_count() const {
    std::lock_guard lock(mutex_);
    return samples_.size();
  }
  uint64_t counter(const std::string& name, const std::string& reason = "") const {
    std::lock_guard lock(mutex_);
    auto it = counters_.find(name + "/" + reason);
    return it == counters_.end() ? 0 : it->second;
  }
  double gauge(const std::string& name) const {
    std::lock_guard lock(mutex_);
    auto it = gauges_.find(name);
    return it == gauges_.end() ? -1.0 : it->second;
  }
  std::vector<std::string> logs() const {
    std::lock_guard lock(mutex_);
    return logs_;
  }
  // Refuse the next n emits with MAR_DROPPED (a full queue).
  void refuse_next(int n) {
    std::lock_guard lock(mutex_);
    refuse_ = n;
  }

  // Waits until pred() holds (checked on every host call and every 10 ms) or timeout passes.
  bool wait_for(const std::function<bool()>& pred,
                std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::unique_lock lock(mutex_);
    while (true) {
      lock.unlock();
      const bool ok = pred();
      lock.lock();
      if (ok) return true;
      if (std::chrono::steady_clock::now() >= deadline) return false;
      changed_.wait_for(lock, std::chrono::milliseconds(10));
    }
  }

 private:
  static test_host* self(const mar_host* h) { return static_cast<test_host*>(h->host_data); }
  mar_status on_emit(const mar_message* m) {
    std::lock_guard lock(mutex_);
    if (refuse_ > 0) {
      --refuse_;
      ++counters_["dropped/queue_full"];
      return MAR_DROPPED;
    }
    if (m->type == MAR_MSG_IMU) samples_.push_back(*m->as.imu);
    changed_.notify_all();
    return MAR_OK;
  }
  void add_count(const char* name, const char* reason, uint64_t delta) {
    std::lock_guard lock(mutex_);
    counters_[std::string(name) + "/" + (reason ? reason : "")] += delta;
    changed_.notify_all();
  }
  void set_gauge(const char* name, double value) {
    std::lock_guard lock(mutex_);
    gauges_[name] = value;
    changed_.notify_all();
  }
  void add_log(const char* message) {
    std::lock_guard lock(mutex_);
    logs_.emplace_back(message);
  }

  mar_host host_{};
  std::string data_dir_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<mar_imu_sample> samples_;
  std::map<std::string, uint64_t> counters_;
  std::map<std::string, double> gauges_;
  std::vector<std::string> logs_;
  int refuse_ = 0;
};

// A stage made by the sensor plugin's factory from its id and params; stopped and destroyed at
// the end of the scope.
class stage_handle {
 public:
  stage_handle(test_host& host, const std::string& id, const nlohmann::json& params) {
    const auto* entry = sensor_plugin_entry();
    const auto* factory =
        static_cast<const mar_stage_factory*>(entry->get_factory(MARIONETTE_STAGE_FACTORY_ID));
    for (uint32_t i = 0; i < factory->count(factory); ++i) {
      if (id != factory->descriptor(factory, i)->id) continue;
      stage_ = factory->create(factory, i, host.raw(), params.dump().c_str(), &error_);
      return;
    }
    throw std::runtime_error("no stage " + id);
  }
  ~stage_handle() {
    if (stage_ == nullptr) return;
    if (started_) stage_->stop(stage_);
    stage_->destroy(stage_);
  }
  stage_handle(const stage_handle&) = delete;
  stage_handle& operator=(const stage_handle&) = delete;

  bool created() const { return stage_ != nullptr; }
  const mar_error& error() const { return error_; }
  mar_status start() {
    const mar_status s = stage_->start(stage_, &error_);
    started_ = s == MAR_OK;
    return s;
  }
  void stop() {
    if (started_) stage_->stop(stage_);
    started_ = false;
  }
  template <class T>
  T& object() {
    return dynamic_cast<T&>(*sdk::detail::box_of(stage_)->object);
  }

 private:
  mar_stage* stage_ = nullptr;
  mar_error error_{};
  bool started_ = false;
};

}  // namespace marionette::sensor::testing
