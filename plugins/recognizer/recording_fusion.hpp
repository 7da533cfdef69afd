// Runs the fusion stage's engine over a recorded gesture (gesture-eval --fusion), so an offline
// recording gets the same gravity-free acceleration and Euler angles the live stream carries.
// Pure function over its inputs (each call has its own engine); thread-safe.
#pragma once

#include <vector>

#include <fusion_params.hpp>

#include "motion_frame.hpp"

namespace marionette::recognizer {

// The raw sample the fusion stage would receive for a recorded frame (gyro, accel, mag when
// known).
mar_imu_sample imu_from_frame(const motion_frame& f, uint64_t seq);

// One fusion engine from the recording's first frame: every frame comes back with linear_accel,
// linear_accel_body and euler filled (and accel, gyro, mag as the engine preprocessed them).
// Frames without gyro or accel are returned unchanged.
std::vector<motion_frame> fuse_recording(const std::vector<motion_frame>& frames,
                                         const fusion::fusion_settings& settings = {});

}  // namespace marionette::recognizer
