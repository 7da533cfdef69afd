// How much of the sphere of directions a set of samples covers: equal-area bins on a latitude /
// longitude grid (bands of equal height in z, which by Archimedes' theorem have equal areas, each
// cut into equal sectors of longitude). Updated one direction at a time, so a live calibration
// page can draw the bins as the user turns the sensor. Not thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "quaternion.hpp"

namespace marionette::fusion {

class sphere_coverage {
 public:
  // 8 x 10 = 80 bins of 0.157 sr each (about 9 degrees by 36 at the equator).
  explicit sphere_coverage(int bands = 8, int sectors = 10);

  // The bin of a direction (any length; -1 for a zero or non-finite vector). Bins are numbered
  // band * sectors + sector; band 0 holds z in [-1, -1 + 2 / bands), sector 0 the longitudes
  // atan2(y, x) in [-pi, -pi + 2 pi / sectors).
  int bin_of(const vec3& direction) const;
  // The unit direction at the middle of a bin (z halfway up its band, the sector's mid longitude).
  vec3 direction_of(int bin) const;
  // Counts the direction; returns its bin (-1 when not counted).
  int add(const vec3& direction);
  void clear();

  // The fraction of the bins holding at least one direction, 0..1.
  double fraction() const { return bins_.empty() ? 0.0 : static_cast<double>(filled_) / bins_.size(); }
  std::size_t filled() const { return filled_; }
  const std::vector<uint32_t>& counts() const { return bins_; }
  int bands() const { return bands_; }
  int sectors() const { return sectors_; }
  // {"bands", "sectors", "fraction", "counts": [...], "directions": [[x, y, z], ...]} (the bins'
  // middles) for a page to draw.
  nlohmann::json to_json() const;

 private:
  int bands_, sectors_;
  std::vector<uint32_t> bins_;
  std::size_t filled_ = 0;
};

}  // namespace marionette::fusion
