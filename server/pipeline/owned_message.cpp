#include "pipeline/owned_message.hpp"

#include <cstring>

namespace marionette::pipeline {

owned_message::owned_message(const mar_message& message) {
  message_.type = message.type;
  switch (message.type) {
    case MAR_MSG_IMU:
      data_.imu = *message.as.imu;
      break;
    case MAR_MSG_MOTION:
      data_.motion = *message.as.motion;
      break;
    case MAR_MSG_GESTURE: {
      const mar_gesture_event& g = *message.as.gesture;
      data_.gesture = g;
      if (g.name) name_ = g.name;
      for (uint32_t i = 0; i < g.candidate_count; ++i) {
        candidate_names_.emplace_back(g.candidates[i].name ? g.candidates[i].name : "");
        candidates_.push_back(g.candidates[i]);
      }
      break;
    }
    case MAR_MSG_POSE: {
      const mar_pose_frame& p = *message.as.pose;
      data_.pose = p;
      rotations_.resize(static_cast<size_t>(p.bone_count) * 4);
      if (p.bone_count) std::memcpy(rotations_.data(), p.rotations, rotations_.size() * sizeof(double));
      break;
    }
  }
  rebind();
}

owned_message::owned_message(owned_message&& other) noexcept
    : message_(other.message_),
      data_(other.data_),
      name_(std::move(other.name_)),
      candidate_names_(std::move(other.candidate_names_)),
      candidates_(std::move(other.candidates_)),
      rotations_(std::move(other.rotations_)) {
  rebind();
}

void owned_message::rebind() {
  switch (message_.type) {
    case MAR_MSG_IMU:
      message_.as.imu = &data_.imu;
      break;
    case MAR_MSG_MOTION:
      message_.as.motion = &data_.motion;
      break;
    case MAR_MSG_GESTURE: {
      mar_gesture_event& g = data_.gesture;
      g.name = g.name ? name_.c_str() : nullptr;
      for (size_t i = 0; i < candidates_.size(); ++i) candidates_[i].name = candidate_names_[i].c_str();
      g.candidates = candidates_.empty() ? nullptr : candidates_.data();
      message_.as.gesture = &g;
      break;
    }
    case MAR_MSG_POSE:
      data_.pose.rotations = reinterpret_cast<const double(*)[4]>(rotations_.data());
      message_.as.pose = &data_.pose;
      break;
    default:
      message_.as.any = nullptr;
  }
}

}  // namespace marionette::pipeline
