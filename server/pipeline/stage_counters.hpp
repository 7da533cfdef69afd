// Counters, gauges and health of one stage: the fixed counters as atomics (bumped on the
// pipeline thread for every message), the named ones per reason, the gauges and the health the
// stage reported behind a mutex (set by stages through the host table from any thread).
// Thread-safe.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace marionette::pipeline {

struct counters_snapshot {
  uint64_t received = 0, emitted = 0, dropped = 0, errors = 0;
  double received_rate = 0, emitted_rate = 0;                     // per second, over the last rate window
  std::map<std::pair<std::string, std::string>, uint64_t> named;  // (name, reason) -> count
  std::map<std::string, double> gauges;
  std::string last_error;
  bool degraded = false;
  std::string health_reason;  // why it is degraded
};

class stage_counters {
 public:
  std::atomic<uint64_t> received{0}, emitted{0}, dropped{0}, errors{0};

  void count(const std::string& name, const std::string& reason, uint64_t delta) {
    if (name == "dropped") dropped.fetch_add(delta, std::memory_order_relaxed);
    if (name == "errors") errors.fetch_add(delta, std::memory_order_relaxed);
    std::lock_guard lock(mutex_);
    named_[{name, reason}] += delta;
  }
  void gauge(const std::string& name, double value) {
    std::lock_guard lock(mutex_);
    gauges_[name] = value;
  }
  // What the stage reported through mar_host.health; true when its state changed.
  bool set_health(bool degraded, std::string reason) {
    std::lock_guard lock(mutex_);
    const bool changed = degraded != degraded_;
    degraded_ = degraded;
    health_reason_ = degraded ? std::move(reason) : std::string();
    return changed;
  }
  // {degraded, reason}, without copying the counters (GET /api/health asks for every stage).
  std::pair<bool, std::string> health() const {
    std::lock_guard lock(mutex_);
    return {degraded_, health_reason_};
  }
  void set_last_error(std::string message) {
    std::lock_guard lock(mutex_);
    last_error_ = std::move(message);
  }
  // Back to nothing counted, for a stage replaced at runtime: its counters describe the new instance
  // (a Prometheus counter may reset; rate() allows for it).
  void reset() {
    received = emitted = dropped = errors = 0;
    std::lock_guard lock(mutex_);
    named_.clear();
    gauges_.clear();
    last_error_.clear();
    degraded_ = false;
    health_reason_.clear();
    last_time_ = received_rate_ = emitted_rate_ = 0;
    last_received_ = last_emitted_ = 0;
  }
  // What snapshot() took, back again (a replacement that failed after reset()).
  void restore(const counters_snapshot& s) {
    received = s.received;
    emitted = s.emitted;
    dropped = s.dropped;
    errors = s.errors;
    std::lock_guard lock(mutex_);
    named_ = s.named;
    gauges_ = s.gauges;
    last_error_ = s.last_error;
    degraded_ = s.degraded;
    health_reason_ = s.health_reason;
  }
  // Called about once a second to refresh the rates.
  void update_rates(double now) {
    const uint64_t r = received.load(std::memory_order_relaxed), e = emitted.load(std::memory_order_relaxed);
    std::lock_guard lock(mutex_);
    if (last_time_ > 0 && now > last_time_) {
      received_rate_ = static_cast<double>(r - last_received_) / (now - last_time_);
      emitted_rate_ = static_cast<double>(e - last_emitted_) / (now - last_time_);
    }
    last_time_ = now;
    last_received_ = r;
    last_emitted_ = e;
  }
  counters_snapshot snapshot() const {
    counters_snapshot s;
    s.received = received.load(std::memory_order_relaxed);
    s.emitted = emitted.load(std::memory_order_relaxed);
    s.dropped = dropped.load(std::memory_order_relaxed);
    s.errors = errors.load(std::memory_order_relaxed);
    std::lock_guard lock(mutex_);
    s.received_rate = received_rate_;
    s.emitted_rate = emitted_rate_;
    s.named = named_;
    s.gauges = gauges_;
    s.last_error = last_error_;
    s.degraded = degraded_;
    s.health_reason = health_reason_;
    return s;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::pair<std::string, std::string>, uint64_t> named_;
  std::map<std::string, double> gauges_;
  std::string last_error_;
  bool degraded_ = false;
  std::string health_reason_;
  double last_time_ = 0, received_rate_ = 0, emitted_rate_ = 0;
  uint64_t last_received_ = 0, last_emitted_ = 0;
};

}  // namespace marionette::pipeline
