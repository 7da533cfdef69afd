// Magnetometer calibration procedure: collects raw readings while the user turns the sensor
// through all orientations, in bounded memory, shows the coverage live, and fits the ellipsoid at
// the end. A reading is kept only when it lies at least min_separation from every kept one (so a
// sensor held still adds nothing and the kept cloud is spread evenly); when the cap is reached the
// separation doubles and the kept set is thinned to it. Not thread-safe: one per procedure.
#pragma once

#include <marionette/plugin.h>

#include <cstddef>
#include <vector>

#include "calibration_state.hpp"
#include "ellipsoid_fit.hpp"
#include "sphere_coverage.hpp"

namespace marionette::fusion {

struct mag_calibration_settings {
  std::size_t max_samples = 2000;  // kept readings, at most
  double min_separation_ut = 1.0;  // starting distance between kept readings (noise is ~0.3 uT)
  ellipsoid_fit_settings fit;
};

class mag_calibration {
 public:
  explicit mag_calibration(const mag_calibration_settings& settings = {});

  // One raw sample; readings without MAR_IMU_HAS_MAG or not finite are ignored. Returns whether
  // the reading was kept. Ignored once finished.
  bool add(const mar_imu_sample& s);
  bool add(const vec3& raw_ut);

  // collecting until finish(), then done or failed.
  calibration_state state() const { return state_; }
  // The live coverage: directions from the centre of the kept readings' bounding box (the fit's
  // centre is not known until the end; the bins are recounted when that estimate moves).
  const sphere_coverage& coverage() const { return coverage_; }
  // Live coverage over the fit's minimum, 0..1.
  double progress() const;
  const std::vector<vec3>& samples() const { return kept_; }
  std::size_t seen() const { return seen_; }
  double separation_ut() const { return separation_; }

  // Fits the kept readings; the state becomes done or failed (the result says why).
  const ellipsoid_fit_result& finish();
  const ellipsoid_fit_result& result() const { return result_; }
  const std::string& reason() const { return result_.reason; }
  void reset();

 private:
  bool far_from_kept(const vec3& v) const;
  void thin();
  void recount();

  mag_calibration_settings settings_;
  calibration_state state_ = calibration_state::collecting;
  std::vector<vec3> kept_;
  vec3 lo_{}, hi_{}, centre_{};
  double separation_;
  std::size_t seen_ = 0;
  sphere_coverage coverage_;
  ellipsoid_fit_result result_;
};

}  // namespace marionette::fusion
