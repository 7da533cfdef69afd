// The broadcaster of one pipeline: encodes each stream message once on the pipeline thread (a
// pose once per encoding some client asked for: JSON text, MPOS binary) and hands the shared
// bytes to every subscribed WebSocket session. Sessions keep only the newest
// pose (a slow client never slows the others or grows memory); a client whose write stays
// blocked longer than the stall timeout is closed by the sweeper.
// Thread-safety: join/leave/stats from any thread; on_message from the pipeline thread.
#pragma once

#include <marionette/plugin.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "config/config.hpp"
#include "stats/fault_log.hpp"
#include "ws/encode.hpp"

namespace marionette::ws {

class session;

// Why a client was cut off for what it sent (counted per kind, one warn line each, rate-limited).
enum class client_fault : unsigned {
  message_too_big,     // a message over websocket.read_message_max (closed with 1009)
  invalid_utf8,        // a text message that is not UTF-8 (closed with 1007)
  protocol_violation,  // any other frame the protocol forbids (closed with 1002)
  handshake_failed,    // an upgrade request Beast refused
};
inline constexpr unsigned client_fault_kinds = 4;
std::string_view to_string(client_fault f);

struct hub_stats {
  uint64_t clients = 0;
  uint64_t connected_total = 0;
  uint64_t frames_sent = 0;     // messages written to clients
  uint64_t poses_replaced = 0;  // poses a slow client never got because a newer one came
  uint64_t queue_dropped = 0;   // gesture/other messages dropped from a full client queue
  uint64_t stalled_closed = 0;  // clients closed because a write stayed blocked
  uint64_t messages_encoded = 0;
  uint64_t faults[client_fault_kinds] = {};  // clients closed per client_fault
};

class hub {
 public:
  hub(std::string pipeline, config::websocket_settings settings);

  const std::string& pipeline() const { return pipeline_; }
  const config::websocket_settings& settings() const { return settings_; }

  // [any-thread] A session joins after its handshake; it is sent the skeleton first.
  void join(const std::shared_ptr<session>& s);
  void leave(const session* s);

  // [pipeline-thread] Every message the pipeline's stages emit.
  void on_message(const mar_message& message);
  // [main-thread] The skeleton to announce (from the synthesizer's extension), before start.
  void set_skeleton(const mar_skeleton* skeleton);
  // [pipeline-thread] A replaced stage's skeleton (or none): kept and announced to every client,
  // before the old one is freed.
  void announce_skeleton(const mar_skeleton* skeleton);
  // [any-thread] Whether a client listens to topic t, and a message for those who do.
  bool wanted(topic t) const;
  void publish(topic t, std::string text);
  // [any-thread] The skeleton message without a connection's topics (GET /api/skeleton).
  nlohmann::json skeleton_json() const;

  // [any-thread] Closes clients whose write is blocked for longer than the stall timeout.
  void sweep(double now);
  // [any-thread] Sends every client a close frame (going away) at shutdown.
  void close_all();
  // [any-thread] A client at `peer` was closed for `f`: counts it and logs it (rate-limited).
  void client_faulted(client_fault f, const std::string& peer, std::string_view detail);

  hub_stats stats() const;

  // Counters bumped by sessions.
  std::atomic<uint64_t> frames_sent{0}, poses_replaced{0}, queue_dropped{0}, stalled_closed{0};

 private:
  std::shared_ptr<const std::string> skeleton_message(unsigned topics) const;
  void broadcast(topic t, std::shared_ptr<const std::string> text, bool is_pose);
  void broadcast_pose(std::shared_ptr<const std::string> json, std::shared_ptr<const std::string> binary);

  std::string pipeline_;
  config::websocket_settings settings_;
  mutable std::mutex mutex_;
  std::vector<std::weak_ptr<session>> sessions_;
  const mar_skeleton* skeleton_ = nullptr;
  std::atomic<uint64_t> connected_total_{0}, encoded_{0};
  std::atomic<uint64_t> faults_[client_fault_kinds] = {};
  stats::fault_log fault_logs_[client_fault_kinds];
  pose_encoder poses_;  // pipeline thread only
};

}  // namespace marionette::ws
