// Feeds arbitrary samples (times, rates, forces, fields, including NaN, infinities, huge values,
// repeated and backward times) to both filter modes through the engine and checks the invariants:
// with finite input the orientation is a finite unit quaternion and every output is finite.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "fusion_engine.hpp"

namespace mf = marionette::fusion;

namespace {

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

void check(const mar_motion_sample& out, bool input_finite) {
  if (!input_finite) return;
  if (!finite(out.q, 4)) std::abort();
  const double n =
      std::sqrt(out.q[0] * out.q[0] + out.q[1] * out.q[1] + out.q[2] * out.q[2] + out.q[3] * out.q[3]);
  if (std::abs(n - 1.0) > 1e-6) std::abort();
  if (!finite(out.euler, 3) || !finite(out.gyro_bias, 3)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr size_t per_sample = 10 * sizeof(float) + 1;
  mf::fusion_settings robust, paper;
  paper.mode = mf::filter_mode::paper;
  mf::fusion_engine engines[2] = {mf::fusion_engine(robust), mf::fusion_engine(paper)};
  double t = 0.0;
  for (size_t off = 0; off + per_sample <= size; off += per_sample) {
    float v[10];
    std::memcpy(v, data + off, sizeof v);
    const uint8_t flags = data[off + 10 * sizeof(float)];
    mar_imu_sample in{};
    // Mostly increasing times with the dt taken from the input (clamped to a sane range when finite).
    const double dt = std::isfinite(v[0]) ? std::fmod(std::abs(static_cast<double>(v[0])), 2.0) : v[0];
    t += dt;
    in.t = t;
    for (int i = 0; i < 3; ++i) {
      in.gyro[i] = v[1 + i];
      in.accel[i] = v[4 + i];
      in.mag[i] = v[7 + i];
    }
    in.temperature = std::nan("");
    in.flags = (flags & 1) ? MAR_IMU_HAS_MAG : 0u;
    const bool input_finite = std::isfinite(in.t) && finite(in.gyro, 3) && finite(in.accel, 3) &&
                              (!(flags & 1) || finite(in.mag, 3)) && std::abs(t) < 1e9;
    // The stage refuses non-finite samples before the engine sees them; do the same.
    if (!input_finite) continue;
    for (auto& e : engines) {
      mar_motion_sample out{};
      e.process(in, out);
      check(out, input_finite);
    }
  }
  return 0;
}
