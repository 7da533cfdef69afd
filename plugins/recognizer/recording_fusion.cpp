#include "recording_fusion.hpp"

#include <fusion_engine.hpp>

namespace marionette::recognizer {

mar_imu_sample imu_from_frame(const motion_frame& f, uint64_t seq) {
  mar_imu_sample s{};
  s.t = f.t;
  s.host_t = f.t;
  s.seq = seq;
  for (int k = 0; k < 3; ++k) {
    s.gyro[k] = f.gyro[k];
    s.accel[k] = f.accel[k];
    s.mag[k] = f.mag[k];
  }
  s.temperature = not_a_number;
  if (known(f.mag)) s.flags |= MAR_IMU_HAS_MAG;
  s.buttons = f.buttons;
  s.pressed = f.pressed;
  s.released = f.released;
  return s;
}

std::vector<motion_frame> fuse_recording(const std::vector<motion_frame>& frames,
                                         const fusion::fusion_settings& settings) {
  if (frames.empty() || !known(frames.front().gyro) || !known(frames.front().accel)) return frames;
  fusion::fusion_engine engine(settings);
  std::vector<motion_frame> out;
  out.reserve(frames.size());
  uint64_t seq = 0;
  for (const auto& f : frames) {
    mar_motion_sample m{};
    engine.process(imu_from_frame(f, seq++), m);
    motion_frame g = frame_from_motion(m);
    g.extra = f.extra;
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace marionette::recognizer
