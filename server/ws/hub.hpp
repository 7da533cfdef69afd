// The broadcaster of one pipeline. The pipeline thread only copies each stream message into the
// hub's queue (one hand-off per message, whatever the number of clients; past a few poses
// waiting there, the newest replaces the last). The hub's fan-out thread encodes it once (a pose once per
// encoding some client asked for: JSON text, MPOS binary), frames it once, and writes the same
// bytes to every subscribed client's socket at once; only a client whose socket is full waits on
// its own strand (ws/client_socket.hpp). Sessions keep only the newest pose (a slow client never
// slows the others or grows memory); a client whose write stays blocked longer than the stall
// timeout is closed by the sweeper.
// Thread-safety: join/leave/stats from any thread; on_message from the pipeline thread.
#pragma once

#include <marionette/plugin.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "config/config.hpp"
#include "pipeline/owned_message.hpp"
#include "stats/fault_log.hpp"
#include "stats/histogram.hpp"
#include "ws/client_socket.hpp"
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
  uint64_t direct_writes = 0;                // frames the socket took at once, on the fan-out thread
  uint64_t waited_writes = 0;                // frames that waited for a full socket
  uint64_t poses_coalesced = 0;              // poses replaced in the hub's queue before the fan-out took them
  uint64_t fanout_dropped = 0;               // other messages dropped from the hub's full queue
  uint64_t faults[client_fault_kinds] = {};  // clients closed per client_fault
  stats::histogram_snapshot handoff_seconds;  // a message leaving the pipeline to its fan-out
  stats::histogram_snapshot fanout_seconds;   // one message written to every client
};

class hub {
 public:
  hub(std::string pipeline, config::websocket_settings settings);
  ~hub();
  hub(const hub&) = delete;
  hub& operator=(const hub&) = delete;

  // Ends the fan-out thread once what is queued is written (the pipeline has stopped).
  void stop();

  const std::string& pipeline() const { return pipeline_; }
  const config::websocket_settings& settings() const { return settings_; }

  // [any-thread] A session joins after its handshake; it is sent the skeleton first.
  void join(const std::shared_ptr<session>& s);
  void leave(const session* s);

  // [pipeline-thread] Every message the pipeline's stages emit.
  void on_message(const mar_message& message);
  // [main-thread] The skeleton to announce (from the synthesizer's extension), before start.
  void set_skeleton(const mar_skeleton* skeleton);
  // [pipeline-thread] A replaced stage's skeleton (or none): kept and announced to every client;
  // returns once no queued pose refers to the old one, which may then be freed.
  void announce_skeleton(const mar_skeleton* skeleton);
  // [any-thread] A client joined or subscribed to `topics`: their messages are wanted from now on.
  void topics_changed(unsigned topics);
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

  // Counters bumped by the sessions' writers.
  writer_counters counters;

 private:
  // One entry of the fan-out queue, in the order the pipeline and the sessions made them.
  struct job {
    enum class kind { message, text, join, leave, skeleton } what = kind::message;
    std::optional<pipeline::owned_message> message;  // message
    topic text_topic = topic::sensor;                // text
    std::string text;                                // text
    std::shared_ptr<session> joined;                 // join
    const session* left = nullptr;                   // leave
    const mar_skeleton* skeleton = nullptr;          // skeleton
    std::shared_ptr<std::promise<void>> done;        // skeleton: set once it is announced
    double queued_at = 0;
  };

  void enqueue(job j);
  void run_fanout();
  void fan_out(job& j);
  void fan_out_message(const mar_message& m);
  void offer_to(topic t, const frame_bytes& frame, bool is_pose);
  void announce_to_all(const mar_skeleton* skeleton);
  frame_bytes skeleton_frame(unsigned topics) const;

  std::string pipeline_;
  config::websocket_settings settings_;
  mutable std::mutex mutex_;  // guards sessions_ and skeleton_
  std::vector<std::weak_ptr<session>> sessions_;
  const mar_skeleton* skeleton_ = nullptr;
  std::atomic<uint64_t> connected_total_{0}, encoded_{0}, stalled_closed_{0};
  std::atomic<uint64_t> coalesced_{0}, fanout_dropped_{0};
  // The topics some client listens to: on_message copies nothing else. Widened at once when a
  // client joins or subscribes, narrowed by the fan-out after each batch.
  std::atomic<unsigned> wanted_topics_{0};
  std::mutex topics_mutex_;
  unsigned pending_topics_ = 0;  // widened since the fan-out last counted
  std::atomic<uint64_t> faults_[client_fault_kinds] = {};
  stats::fault_log fault_logs_[client_fault_kinds];
  // From a message leaving the pipeline to its fan-out starting, and the fan-out itself: 10 us
  // (an idle hub) to 100 ms (a machine out of CPU).
  stats::histogram handoff_seconds_{0.00001, 0.000025, 0.00005, 0.0001, 0.00025, 0.0005, 0.001,
                                    0.0025,  0.005,    0.01,    0.025,  0.05,    0.1};
  stats::histogram fanout_seconds_{0.00001, 0.000025, 0.00005, 0.0001, 0.00025, 0.0005, 0.001,
                                   0.0025,  0.005,    0.01,    0.025,  0.05,    0.1};

  // The fan-out queue, and what only the fan-out thread touches.
  std::mutex queue_mutex_;
  std::condition_variable queue_ready_;
  std::deque<job> queue_;
  std::size_t poses_waiting_ = 0;  // poses in queue_
  bool stopping_ = false;
  std::vector<std::weak_ptr<session>> targets_;  // fan-out thread only
  pose_encoder poses_;                           // fan-out thread only
  std::thread fanout_;
};

}  // namespace marionette::ws
