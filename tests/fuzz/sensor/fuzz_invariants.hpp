// Invariants every sensor fuzz target checks on each sample a parser lets through.
#pragma once

#include "sensor/sample_checker.hpp"

#include <cmath>
#include <cstdlib>
#include <vector>

namespace marionette::sensor::fuzzing {

inline void require(bool condition) {
  if (!condition) std::abort();
}

// Collects samples and aborts on any that is not finite or not within the default range.
class checking_receiver final : public sample_receiver {
 public:
  void on_sample(const mar_imu_sample& s) override {
    const range_limits limits;
    for (int i = 0; i < 3; ++i) {
      require(std::isfinite(s.gyro[i]) && std::fabs(s.gyro[i]) <= limits.gyro_dps * deg_to_rad);
      require(std::isfinite(s.accel[i]) && std::fabs(s.accel[i]) <= limits.accel_g * standard_gravity);
      if (s.flags & MAR_IMU_HAS_MAG)
        require(std::isfinite(s.mag[i]) && std::fabs(s.mag[i]) <= limits.mag_ut);
      else
        require(std::isnan(s.mag[i]));
    }
    require(std::isfinite(s.t));
    require(!has_last_ || s.t >= last_t_);
    if (s.flags & MAR_IMU_HAS_TEMPERATURE) require(std::isfinite(s.temperature));
    require((s.pressed & s.released) == 0);
    require((s.pressed & ~s.buttons) == 0 && (s.released & s.buttons) == 0);
    has_last_ = true;
    last_t_ = s.t;
    samples.push_back(s);
  }
  void on_drop(drop_reason) override {}
  void on_sequence_gap(uint64_t missing) override { require(missing > 0); }

  std::vector<mar_imu_sample> samples;

 private:
  bool has_last_ = false;
  double last_t_ = 0;
};

}  // namespace marionette::sensor::fuzzing
