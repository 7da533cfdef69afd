#include "sphere_coverage.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace marionette::fusion {

sphere_coverage::sphere_coverage(int bands, int sectors) : bands_(bands), sectors_(sectors) {
  if (bands < 1 || sectors < 1)
    throw std::invalid_argument("sphere_coverage: bands and sectors must be >= 1");
  bins_.assign(static_cast<std::size_t>(bands) * static_cast<std::size_t>(sectors), 0);
}

int sphere_coverage::bin_of(const vec3& d) const {
  const double n = norm(d);
  if (!(n > 0.0) || !std::isfinite(n)) return -1;
  constexpr double pi = 3.14159265358979323846;
  const double z = std::clamp(d[2] / n, -1.0, 1.0);
  const int band = std::min(bands_ - 1, static_cast<int>((z + 1.0) * 0.5 * bands_));
  const double longitude = std::atan2(d[1], d[0]);  // -pi..pi
  const int sector = std::clamp(static_cast<int>((longitude + pi) / (2.0 * pi) * sectors_), 0, sectors_ - 1);
  return band * sectors_ + sector;
}

vec3 sphere_coverage::direction_of(int bin) const {
  constexpr double pi = 3.14159265358979323846;
  const int band = bin / sectors_, sector = bin % sectors_;
  const double z = -1.0 + (2.0 * band + 1.0) / bands_;
  const double longitude = -pi + (2.0 * sector + 1.0) * pi / sectors_;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(longitude), r * std::sin(longitude), z};
}

int sphere_coverage::add(const vec3& direction) {
  const int bin = bin_of(direction);
  if (bin < 0) return bin;
  if (bins_[static_cast<std::size_t>(bin)]++ == 0) ++filled_;
  return bin;
}

void sphere_coverage::clear() {
  std::fill(bins_.begin(), bins_.end(), 0u);
  filled_ = 0;
}

nlohmann::json sphere_coverage::to_json() const {
  nlohmann::json directions = nlohmann::json::array();
  for (int bin = 0; bin < static_cast<int>(bins_.size()); ++bin) {
    const vec3 d = direction_of(bin);
    directions.push_back({d[0], d[1], d[2]});
  }
  return {{"bands", bands_},
          {"sectors", sectors_},
          {"fraction", fraction()},
          {"counts", bins_},
          {"directions", directions}};
}

}  // namespace marionette::fusion
