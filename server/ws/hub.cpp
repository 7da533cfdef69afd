#include "ws/hub.hpp"

#include <spdlog/spdlog.h>
#include <marionette/pose_codec.hpp>
#include <marionette/stream_json.hpp>

#include <algorithm>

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

hub::hub(std::string pipeline, config::websocket_settings settings)
    : pipeline_(std::move(pipeline)), settings_(settings) {}

std::shared_ptr<const std::string> hub::skeleton_message(unsigned topics) const {
  return std::make_shared<const std::string>(encode_skeleton(skeleton_, pipeline_, topics));
}

void hub::set_skeleton(const mar_skeleton* skeleton) {
  std::lock_guard lock(mutex_);
  skeleton_ = skeleton;
}

void hub::announce_skeleton(const mar_skeleton* skeleton) {
  std::vector<std::shared_ptr<session>> everyone;
  {
    std::lock_guard lock(mutex_);
    skeleton_ = skeleton;
    for (const auto& w : sessions_)
      if (auto s = w.lock()) everyone.push_back(std::move(s));
  }
  for (const auto& s : everyone) s->offer(skeleton_message(s->topics()), false);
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
  broadcast(t, std::make_shared<const std::string>(std::move(text)), false);
}

void hub::join(const std::shared_ptr<session>& s) {
  std::shared_ptr<const std::string> hello;
  {
    std::lock_guard lock(mutex_);
    sessions_.push_back(s);
    hello = skeleton_message(s->topics());
  }
  connected_total_.fetch_add(1);
  s->offer(std::move(hello), false);
}

void hub::leave(const session* s) {
  std::lock_guard lock(mutex_);
  std::erase_if(sessions_, [s](const std::weak_ptr<session>& w) {
    const auto p = w.lock();
    return !p || p.get() == s;
  });
}

void hub::broadcast(topic t, std::shared_ptr<const std::string> text, bool is_pose) {
  std::vector<std::shared_ptr<session>> targets;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : sessions_)
      if (auto s = w.lock(); s && (s->topics() & topic_bit(t))) targets.push_back(std::move(s));
  }
  for (const auto& s : targets) s->offer(text, is_pose);
}

void hub::broadcast_pose(std::shared_ptr<const std::string> json, std::shared_ptr<const std::string> binary) {
  std::vector<std::shared_ptr<session>> targets;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : sessions_)
      if (auto s = w.lock(); s && (s->topics() & topic_bit(topic::pose))) targets.push_back(std::move(s));
  }
  for (const auto& s : targets) {
    const auto& text = s->encoding() == pose_encoding::binary ? binary : json;
    if (text) s->offer(text, true);
  }
}

void hub::on_message(const mar_message& m) {
  topic t;
  switch (m.type) {
    case MAR_MSG_POSE:
      t = topic::pose;
      break;
    case MAR_MSG_GESTURE:
      t = topic::gesture;
      break;
    case MAR_MSG_MOTION:
      t = topic::motion;
      break;
    case MAR_MSG_IMU:
      t = topic::imu;
      break;
    default:
      return;
  }
  // A stage that switches skeletons announces the new one to everybody first.
  if (m.type == MAR_MSG_POSE && m.as.pose->skeleton) {
    std::vector<std::shared_ptr<session>> everyone;
    {
      std::lock_guard lock(mutex_);
      if (m.as.pose->skeleton != skeleton_) {
        skeleton_ = m.as.pose->skeleton;
        for (const auto& w : sessions_)
          if (auto s = w.lock()) everyone.push_back(std::move(s));
      }
    }
    for (const auto& s : everyone) s->offer(skeleton_message(s->topics()), false);
  }
  // Encode only when somebody listens to the topic, and a pose once per encoding in use.
  bool wanted = false, want_json = false, want_binary = false;
  {
    std::lock_guard lock(mutex_);
    for (const auto& w : sessions_)
      if (auto s = w.lock(); s && (s->topics() & topic_bit(t))) {
        wanted = true;
        (s->encoding() == pose_encoding::binary ? want_binary : want_json) = true;
      }
  }
  if (!wanted) return;
  if (m.type == MAR_MSG_POSE) {
    std::shared_ptr<const std::string> json, binary;
    if (want_json) json = std::make_shared<const std::string>(poses_.encode(*m.as.pose));
    if (want_binary) binary = std::make_shared<const std::string>(mpos::encode(*m.as.pose));
    encoded_.fetch_add((want_json ? 1 : 0) + (want_binary ? 1 : 0), std::memory_order_relaxed);
    broadcast_pose(std::move(json), std::move(binary));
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
  broadcast(t, std::make_shared<const std::string>(std::move(text)), false);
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
    stalled_closed.fetch_add(1);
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
  s.frames_sent = frames_sent.load();
  s.poses_replaced = poses_replaced.load();
  s.queue_dropped = queue_dropped.load();
  s.stalled_closed = stalled_closed.load();
  s.messages_encoded = encoded_.load();
  for (unsigned i = 0; i < client_fault_kinds; ++i) s.faults[i] = faults_[i].load();
  return s;
}

}  // namespace marionette::ws
