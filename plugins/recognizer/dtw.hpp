// Multidimensional dynamic time warping (paper section 4.2, equations 15 to 19).
//
// The distance is the cumulative Euclidean local cost along the optimal warping path (eq 18)
// divided by the length P of that path (eq 15, 19). Paths stay inside a Sakoe-Chiba band around
// the (length-scaled) diagonal. Two implementations give the same result: dtw_reference (a full
// matrix, written to be obviously right) and dtw_distance (band-only rows, lower bounds and early
// abandoning). All functions are pure and thread-safe.
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

#include "series.hpp"

namespace marionette::recognizer {

struct dtw_settings {
  // Half-width of the Sakoe-Chiba band as a fraction of the longer series (default 20 %). The band
  // is centred on the diagonal scaled to the two lengths and is at least one cell wide. 1 or more
  // means no band.
  double band_fraction = 0.2;
  // Series whose lengths differ by more than this ratio are not compared (distance = infinity).
  double max_length_ratio = 2.0;
};

inline constexpr double dtw_infinity = std::numeric_limits<double>::infinity();

// Result of a comparison: the normalised distance (eq 19), the raw cumulative cost and P.
struct dtw_result {
  double distance = dtw_infinity;
  double cost = dtw_infinity;
  std::size_t path_length = 0;
};

// Euclidean local cost d(x_i, y_j) between two rows of equal size.
double local_cost(const double* x, const double* y, std::size_t dims);

// Band half-width (in cells) used for series of lengths n and m.
std::size_t band_width(std::size_t n, std::size_t m, const dtw_settings& settings);

// True when the pair passes the length-ratio guard.
bool lengths_comparable(std::size_t n, std::size_t m, const dtw_settings& settings);

// The reference: the full cumulative matrix D (eq 18) with its path lengths, band applied as a
// mask. Ties between predecessors prefer the diagonal, then (i-1, j), then (i, j-1).
dtw_result dtw_reference(const series& x, const series& y, const dtw_settings& settings = {});

// The fast path: only band cells are visited, two rows are kept; stops early and returns infinity
// as soon as the normalised distance is certain to exceed `abandon_above` (pass infinity to get
// the exact distance always). When it returns a finite distance, it equals dtw_reference's.
dtw_result dtw_distance(const series& x, const series& y, const dtw_settings& settings = {},
                        double abandon_above = dtw_infinity);

// Lower bounds of the normalised distance, exact for these settings (never above dtw_distance).
// LB_Kim: the first and last cells lie on every path.
double lower_bound_kim(const series& x, const series& y);
// LB_Keogh: each row of x is matched at least once inside its band; `upper` and `lower` are the
// envelope of y for x's length (see envelope()).
struct envelope {
  std::size_t query_length = 0;
  std::size_t template_length = 0;
  series upper, lower;
};
envelope make_envelope(const series& y, std::size_t query_length, const dtw_settings& settings = {});
double lower_bound_keogh(const series& x, const envelope& env);

// Open-end DTW (early recognition): x is the prefix of a gesture in progress, y a whole template.
// Returns the best normalised distance of x against any prefix y[0..j] allowed by the length
// ratio guard, and that j + 1 in `matched` (the template progress is matched / y.length()).
struct open_end_result {
  double distance = dtw_infinity;
  std::size_t matched = 0;
};
open_end_result dtw_open_end(const series& x, const series& y, const dtw_settings& settings = {});

// Incremental open-end DTW: one row of the cumulative matrix per live sample, so a gesture in
// progress costs O(template length) per sample. Not thread-safe; one per (gesture, template).
class open_end_matcher {
 public:
  open_end_matcher(const series* templ, const dtw_settings& settings);
  // Adds the next row of the live gesture and returns the best prefix match so far.
  open_end_result push(const double* row);
  std::size_t rows() const { return rows_; }

 private:
  const series* templ_;
  dtw_settings settings_;
  std::size_t rows_ = 0;
  std::vector<double> cost_, next_cost_;
  std::vector<std::size_t> len_, next_len_;
};

}  // namespace marionette::recognizer
