// Calibration values in the layout of the fusion stage's params.calibration: vectors as 3 numbers,
// matrices as 3 rows, non-finite numbers as null. Pure functions: thread-safe.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

#include "preprocessing.hpp"

namespace marionette::fusion {

inline nlohmann::json number_json(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

inline nlohmann::json vec3_json(const vec3& v) {
  return nlohmann::json::array({number_json(v[0]), number_json(v[1]), number_json(v[2])});
}

inline nlohmann::json matrix_rows_json(const matrix3& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(vec3_json({m[3 * i], m[3 * i + 1], m[3 * i + 2]}));
  return rows;
}

}  // namespace marionette::fusion
