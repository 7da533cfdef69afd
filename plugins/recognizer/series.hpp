// A multichannel time series: n rows of `dims` values, row-major, with the time of each row.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace marionette::recognizer {

// One gesture (or template) as the DTW sees it. A plain value type; not thread-safe to mutate
// from several threads, safe to read concurrently.
struct series {
  std::size_t dims = 0;
  std::vector<double> values;  // length() * dims, row-major
  std::vector<double> t;       // time of each row, s (may be empty when unknown)

  series() = default;
  explicit series(std::size_t d) : dims(d) {}

  std::size_t length() const { return dims == 0 ? 0 : values.size() / dims; }
  bool empty() const { return length() == 0; }
  std::span<const double> row(std::size_t i) const { return {values.data() + i * dims, dims}; }
  std::span<double> row(std::size_t i) { return {values.data() + i * dims, dims}; }
  void push_back(std::span<const double> r, double time) {
    values.insert(values.end(), r.begin(), r.end());
    t.push_back(time);
  }
  // Duration from the first to the last row (0 for fewer than two rows or unknown times).
  double duration() const { return t.size() < 2 ? 0.0 : t.back() - t.front(); }
};

}  // namespace marionette::recognizer
