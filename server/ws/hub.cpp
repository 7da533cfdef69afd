#include "ws/hub.hpp"

#include <spdlog/spdlog.h>
#include <marionette/pose_codec.hpp>
#include <marionette/stream_json.hpp>

#include <algorithm>
#include <chrono>

#include "ws/frame.hpp"
#include "ws/session.hpp"

namespace marionette::ws {

std::string_view to_string(client_fault f) {
  switch (f) {
    case client_fault::message_too_big:
      return "message_too_big";
    case client_fault::invalid_utf8:
      return "invalid_utf8";
    case client_fault::protocol_violation:
      return "protocol_violation";
    case client_fault::handshake_failed:
      return "handshake_failed";
  }
  return "unknown";
}

namespace {
double monotonic_now() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// Messages (poses aside) the hub's queue holds for a fan-out that fell behind.
constexpr std::size_t queue_limit = 1024;
// Poses that wait for the fan-out before the newest replaces the last of them.
constexpr std::size_t poses_waiting_limit = 4;

std::optional<topic> topic_of(mar_message_type type) {
  switch (type) {
    case MAR_MSG_POSE:
      return topic::pose;
    case MAR_MSG_GESTURE:
      return topic::gesture;
    case MAR_MSG_MOTION:
      return topic::motion;
    case MAR_MSG_IMU:
      return topic::imu;
  }
  return std::nullopt;
}
}  // namespace

hub::hub(std::string pipeline, config::websocket_settings settings)
    : pipeline_(std::move(pipeline)), settings_(settings), fanout_([this] { run_fanout(); }) {}

hub::~hub() { stop(); }

void hub::stop() {
  {
    std::lock_guard lock(queue_mutex_);
    stopping_ = true;
  }
  queue_ready_.notify_one();
  if (fanout_.joinable()) fanout_.join();
}

frame_bytes hub::skeleton_frame(unsigned topics) const {
  return make_frame(encode_skeleton(skeleton_, pipeline_, topics), false);
}

void hub::set_skeleton(const mar_skeleton* skeleton) {
  std::lock_guard lock(mutex_);
  skeleton_ = skeleton;
}

void hub::announce_skeleton(const mar_skeleton* skeleton) {
  job j;
  j.what = job::kind::skeleton;
  j.skeleton = skeleton;
  j.done = std::make_shared<std::promise<void>>();
  auto announced = j.done->get_future();
  enqueue(std::move(j));
  announced.wait();
}

nlohmann::json hub::skeleton_json() const {
  std::lock_guard lock(mutex_);
  return stream_json::skeleton_message(skeleton_, pipeline_);
}

bool hub::wanted(topic t) const {
  std::lock_guard lock(mutex_);
  for (const auto& w : sessions_)
    if (auto s = w.lock(); s && (s->topics() & topic_bit(t))) return true;
  return false;
}

void hub::publish(topic t, std::string text) {
  job j;
  j.what = job::kind::text;
  j.text_topic = t;
  j.text = std::move(text);
  enqueue(std::move(j));
}

void hub::join(const std::shared_ptr<session>& s) {
  {
    std::lock_guard lock(mutex_);
    sessions_.push_back(s);
  }
  connected_total_.fetch_add(1);
  topics_changed(s->topics());
  // Through the queue, so the skeleton reaches the client before any pose.
  job j;
  j.what = job::kind::join;
  j.joined = s;
  enqueue(std::move(j));
}

void hub::leave(const session* s) {
  bool found = false;
  {
    std::lock_guard lock(mutex_);
    std::erase_if(sessions_, [s, &found](const std::weak_ptr<session>& w) {
      const auto p = w.lock();
      if (p.get() == s) found = true;
      return !p || p.get() == s;
    });
  }
  if (!found) return;  // left already (the sweeper and the session's end both say so)
  job j;
  j.what = job::kind::leave;
  j.left = s;
  enqueue(std::move(j));
}

void hub::on_message(const mar_message& m) {
  const auto t = topic_of(m.type);
  // Nothing is copied for a topic nobody listens to (a motion or imu stream at the sensor's rate).
  if (!t || !(wanted_topics_.load(std::memory_order_relaxed) & topic_bit(*t))) return;
  job j;
  j.what = job::kind::message;
  j.message.emplace(m);
  enqueue(std::move(j));
}

void hub::topics_changed(unsigned topics) {
  std::lock_guard lock(topics_mutex_);
  wanted_topics_.fetch_or(topics);
  pending_topics_ |= topics;
}

void hub::enqueue(job j) {
  j.queued_at = monotonic_now();
  {
    std::lock_guard lock(queue_mutex_);
    if (stopping_) {
      if (j.done) j.done->set_value();
      return;
    }
    if (j.what == job::kind::message && j.message->view().type == MAR_MSG_POSE) {
      // A pipeline that caught up after a stall emits its poses back to back: a few wait, so that
      // clients get them all; past that only the newest of those waiting is kept, replaced in its
      // place, as each client keeps only its newest.
      if (poses_waiting_ >= poses_waiting_limit) {
        for (auto it = queue_.rbegin(); it != queue_.rend(); ++it)
          if (it->what == job::kind::message && it->message->view().type == MAR_MSG_POSE) {
            it->message.reset();
            it->message.emplace(std::move(*j.message));
            it->queued_at = j.queued_at;
            coalesced_.fetch_add(1, std::memory_order_relaxed);
            return;
          }
      }
      ++poses_waiting_;
    } else if ((j.what == job::kind::message || j.what == job::kind::text) && queue_.size() >= queue_limit) {
      fanout_dropped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    queue_.push_back(std::move(j));
  }
  queue_ready_.notify_one();
}

void hub::run_fanout() {
  std::deque<job> batch;
  for (;;) {
    {
      std::unique_lock lock(queue_mutex_);
      queue_ready_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, and everything queued is written
      batch.swap(queue_);
      poses_waiting_ = 0;
    }
    for (job& j : batch) fan_out(j);
    batch.clear();
    // The exact set of topics listened to, now that leaves and unsubscriptions are in.
    unsigned topics = 0;
    for (const auto& w : targets_)
      if (auto s = w.lock()) topics |= s->topics();
    std::lock_guard lock(topics_mutex_);
    wanted_topics_.store(topics | pending_topics_);  // with those that changed meanwhile
    pending_topics_ = 0;
  }
}

void hub::fan_out(job& j) {
  switch (j.what) {
    case job::kind::message: {
      const double started = monotonic_now();
      handoff_seconds_.observe(started - j.queued_at);
      fan_out_message(j.message->view());
      fanout_seconds_.observe(monotonic_now() - started);
      return;
    }
    case job::kind::text:
      encoded_.fetch_add(1, std::memory_order_relaxed);
      return offer_to(j.text_topic, make_frame(j.text, false), false);
    case job::kind::join: {
      targets_.push_back(j.joined);
      frame_bytes hello;
      {
        std::lock_guard lock(mutex_);
        hello = skeleton_frame(j.joined->topics());
      }
      j.joined->offer(hello, false);
      return;
    }
    case job::kind::leave:
      std::erase_if(targets_, [&j](const std::weak_ptr<session>& w) {
        const auto p = w.lock();
        return !p || p.get() == j.left;
      });
      return;
    case job::kind::skeleton:
      announce_to_all(j.skeleton);
      j.done->set_value();
      return;
  }
}

void hub::announce_to_all(const mar_skeleton* skeleton) {
  std::lock_guard lock(mutex_);
  skeleton_ = skeleton;
  for (const auto& w : targets_)
    if (auto s = w.lock()) s->offer(skeleton_frame(s->topics()), false);
}

void hub::offer_to(topic t, const frame_bytes& frame, bool is_pose) {
  for (const auto& w : targets_)
    if (auto s = w.lock(); s && (s->topics() & topic_bit(t))) s->offer(frame, is_pose);
}

void hub::fan_out_message(const mar_message& m) {
  const topic t = *topic_of(m.type);
  // A stage that switches skeletons announces the new one to everybody first.
  if (m.type == MAR_MSG_POSE && m.as.pose->skeleton) {
    bool changed;
    {
      std::lock_guard lock(mutex_);
      changed = m.as.pose->skeleton != skeleton_;
    }
    if (changed) announce_to_all(m.as.pose->skeleton);
  }
  // Encode only when somebody listens to the topic, and a pose once per encoding in use.
  bool want_json = false, want_binary = false;
  for (const auto& w : targets_)
    if (auto s = w.lock(); s && (s->topics() & topic_bit(t)))
      (m.type == MAR_MSG_POSE && s->encoding() == pose_encoding::binary ? want_binary : want_json) = true;
  if (!want_json && !want_binary) return;
  if (m.type == MAR_MSG_POSE) {
    frame_bytes json, binary;
    if (want_json) json = make_frame(poses_.encode(*m.as.pose), false);
    if (want_binary) binary = make_frame(mpos::encode(*m.as.pose), true);
    encoded_.fetch_add((want_json ? 1 : 0) + (want_binary ? 1 : 0), std::memory_order_relaxed);
    for (const auto& w : targets_)
      if (auto s = w.lock(); s && (s->topics() & topic_bit(t))) {
        const frame_bytes& frame = s->encoding() == pose_encoding::binary ? binary : json;
        if (frame) s->offer(frame, true);
      }
    return;
  }
  std::string text;
  switch (m.type) {
    case MAR_MSG_GESTURE:
      text = encode_gesture(*m.as.gesture);
      break;
    case MAR_MSG_MOTION:
      text = encode_motion(*m.as.motion);
      break;
    case MAR_MSG_IMU:
      text = encode_imu(*m.as.imu);
      break;
    default:
      return;
  }
  encoded_.fetch_add(1, std::memory_order_relaxed);
  offer_to(t, make_frame(text, false), false);
}

void hub::sweep(double now) {
  std::vector<std::shared_ptr<session>> stalled;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : sessions_)
      if (auto s = w.lock(); s && s->write_blocked_for(now) > settings_.stall_timeout)
        stalled.push_back(std::move(s));
  }
  for (const auto& s : stalled) {
    stalled_closed_.fetch_add(1);
    spdlog::warn("[{}] closing a WebSocket client whose write has been blocked for more than {} s", pipeline_,
                 settings_.stall_timeout);
    s->abort();
    leave(s.get());
  }
}

void hub::close_all() {
  std::vector<std::shared_ptr<session>> everyone;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : sessions_)
      if (auto s = w.lock()) everyone.push_back(std::move(s));
  }
  for (const auto& s : everyone) s->close_going_away();
}

void hub::client_faulted(client_fault f, const std::string& peer, std::string_view detail) {
  const auto i = static_cast<unsigned>(f);
  faults_[i].fetch_add(1, std::memory_order_relaxed);
  const auto left_out = fault_logs_[i].admit(stats::fault_log::monotonic_now());
  if (!left_out) return;
  if (*left_out == 0)
    spdlog::warn("[{}] WebSocket client {} closed: {} ({})", pipeline_, peer, to_string(f), detail);
  else
    spdlog::warn("[{}] WebSocket client {} closed: {} ({}); {} more like it not logged", pipeline_, peer,
                 to_string(f), detail, *left_out);
}

hub_stats hub::stats() const {
  hub_stats s;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : sessions_)
      if (!w.expired()) ++s.clients;
  }
  s.connected_total = connected_total_.load();
  s.frames_sent = counters.frames_sent.load();
  s.poses_replaced = counters.poses_replaced.load();
  s.queue_dropped = counters.queue_dropped.load();
  s.direct_writes = counters.direct_writes.load();
  s.waited_writes = counters.waited_writes.load();
  s.stalled_closed = stalled_closed_.load();
  s.messages_encoded = encoded_.load();
  s.poses_coalesced = coalesced_.load();
  s.fanout_dropped = fanout_dropped_.load();
  s.handoff_seconds = handoff_seconds_.snapshot();
  s.fanout_seconds = fanout_seconds_.snapshot();
  for (unsigned i = 0; i < client_fault_kinds; ++i) s.faults[i] = faults_[i].load();
  return s;
}

}  // namespace marionette::ws
