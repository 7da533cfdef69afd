// Magnetometer hard and soft iron from raw samples: a general quadric fitted by least squares to
// the raw readings (uT), which for an undisturbed field lie on an ellipsoid
// (raw - offset)^T Q (raw - offset) = 1. The result is in the preprocessing's model
// m = M (raw - offset): M is the symmetric square root of Q scaled to det M = 1, so |m| is the
// ellipsoid's geometric mean radius, field_ut (the overall scale of a soft iron distortion is not
// observable from the magnetometer alone). A fit is refused, with a reason a user can act on, when
// the samples are too few, cover too little of the sphere, do not lie on an ellipsoid, or give an
// implausible field. Pure functions: thread-safe.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "preprocessing.hpp"
#include "quaternion.hpp"
#include "sphere_coverage.hpp"

namespace marionette::fusion {

struct ellipsoid_fit_settings {
  std::size_t min_samples = 100;  // the quadric has 9 degrees of freedom; noise needs many more
  double min_coverage = 0.6;      // fraction of sphere_coverage's bins that must hold a sample
  double max_residual = 0.05;     // RMS relative deviation of |m| from field_ut
  double min_field_ut = 15.0;     // Earth's field is 25..65 uT; outside 15..100 something is wrong
  double max_field_ut = 100.0;
  double max_axis_ratio = 3.0;  // longest over shortest radius: beyond, not a soft iron distortion
};

struct ellipsoid_fit_result {
  bool ok = false;
  std::string reason;          // why it was refused, "" when ok
  vec3 offset{};               // hard iron, uT
  matrix3 matrix = identity3;  // soft iron, symmetric, det 1
  double field_ut = 0.0;       // |M (raw - offset)|: the geometric mean radius, uT
  double residual = 0.0;       // RMS of (|M (raw - offset)| - field) / field
  double coverage = 0.0;       // fraction of the bins holding a direction from the offset
  double axis_ratio = 0.0;     // longest over shortest radius of the ellipsoid
  std::size_t samples = 0;
  bool ellipsoid = false;  // the quadric was an ellipsoid (offset, matrix, field are set)

  // {"ok", "reason", "calibration": {"mag_offset", "mag_matrix"} (only when ok: merge it into the
  // fusion stage's params.calibration), "quality": {"field_ut", "residual", "coverage",
  // "axis_ratio", "samples", "ellipsoid"}}.
  nlohmann::json to_json() const;
};

ellipsoid_fit_result fit_ellipsoid(const std::vector<vec3>& raw, const ellipsoid_fit_settings& settings = {});

// The coverage of the directions of the samples seen from centre (the fit's measure, from its centre).
double direction_coverage(const std::vector<vec3>& samples, const vec3& centre);

}  // namespace marionette::fusion
