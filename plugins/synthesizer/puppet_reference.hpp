// The hand orientation that puppetry measures from, and its resets (issue: a user who picks the
// sensor up in another grip must be able to re-centre). "full" takes the current hand orientation
// as the reference; "heading" takes only its turn about the vertical, so the avatar's arm faces
// forward again while keeping its tilt. The reference moves to the new one over `blend` seconds of
// sensor time: the avatar does not jump. Not thread-safe (the synthesizer's pipeline thread).
#pragma once

#include <optional>
#include <string_view>

#include "rotation.hpp"

namespace marionette::synthesizer {

enum class reset_mode { heading, full };
// "heading" or "full"; nullopt for another name.
std::optional<reset_mode> parse_reset_mode(std::string_view name);

class puppet_reference {
 public:
  explicit puppet_reference(double blend = 0.3) : blend_(blend) {}

  // The hand's rotation since the reference, in the earth frame, for a sample at sensor time t
  // with orientation q (sensor to earth). The first sample becomes the reference.
  quat relative(const quat& q, double t);
  // From the next sample on, measure from a new reference (blended in). false when no sample has
  // been seen yet: there is no hand orientation to take.
  bool reset(reset_mode mode);
  bool blending() const { return blend_start_.has_value(); }
  double blend() const { return blend_; }

 private:
  quat effective(double t);

  double blend_;
  std::optional<quat> reference_;  // where the reference is going (or is)
  quat from_ = quat::Identity();   // where it was when the reset came
  std::optional<double> blend_start_;
  quat last_q_ = quat::Identity();
  double last_t_ = 0.0;
};

}  // namespace marionette::synthesizer
