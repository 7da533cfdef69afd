// The BROAD benchmark's orientation error metric (DESIGN 7.2): q_err = q_est ⊗ q_true⁻¹ in the
// earth frame; total = 2 acos|w|, heading = 2 atan(|z|/|w|), inclination = 2 acos(√(w²+z²)); RMSE
// over the scored samples. No heading alignment. Plain values: thread-safe.
#pragma once

#include <cstddef>

#include "quaternion.hpp"

namespace marionette::fusion {

struct orientation_error {
  double total = 0.0, heading = 0.0, inclination = 0.0;  // rad
};

orientation_error broad_error(const quat& estimate, const quat& truth);

class rmse_accumulator {
 public:
  void add(const orientation_error& e) {
    total_ += e.total * e.total;
    heading_ += e.heading * e.heading;
    inclination_ += e.inclination * e.inclination;
    ++count_;
  }
  std::size_t count() const { return count_; }
  double total_deg() const;
  double heading_deg() const;
  double inclination_deg() const;

 private:
  double total_ = 0.0, heading_ = 0.0, inclination_ = 0.0;
  std::size_t count_ = 0;
};

}  // namespace marionette::fusion
