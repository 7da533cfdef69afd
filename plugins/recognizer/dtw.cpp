#include "dtw.hpp"

#include <algorithm>
#include <cmath>

namespace marionette::recognizer {

namespace {

// Centre of the band in y for row i of x: the diagonal scaled to the two lengths.
inline double band_centre(std::size_t i, std::size_t n, std::size_t m) {
  if (n <= 1) return 0.0;
  return static_cast<double>(i) * static_cast<double>(m - 1) / static_cast<double>(n - 1);
}

// The band cells [lo, hi] of row i (inclusive).
struct band_range {
  std::size_t lo, hi;
};
inline band_range band_of_row(std::size_t i, std::size_t n, std::size_t m, std::size_t w) {
  if (n <= 1 || m <= 1) return {0, m - 1};
  const double c = band_centre(i, n, m);
  const double lo = std::ceil(c - static_cast<double>(w) - 1e-9);
  const double hi = std::floor(c + static_cast<double>(w) + 1e-9);
  return {lo < 0 ? 0 : static_cast<std::size_t>(lo), std::min(m - 1, static_cast<std::size_t>(hi))};
}

// Distance of point x to the box [lower, upper] (per dimension), Euclidean.
inline double box_distance(const double* x, const double* lower, const double* upper, std::size_t dims) {
  double sum = 0.0;
  for (std::size_t d = 0; d < dims; ++d) {
    const double e = x[d] > upper[d] ? x[d] - upper[d] : (x[d] < lower[d] ? lower[d] - x[d] : 0.0);
    sum += e * e;
  }
  return std::sqrt(sum);
}

}  // namespace

double local_cost(const double* x, const double* y, std::size_t dims) {
  double sum = 0.0;
  for (std::size_t d = 0; d < dims; ++d) {
    const double e = x[d] - y[d];
    sum += e * e;
  }
  return std::sqrt(sum);
}

bool lengths_comparable(std::size_t n, std::size_t m, const dtw_settings& settings) {
  if (n == 0 || m == 0) return false;
  const double ratio = static_cast<double>(std::max(n, m)) / static_cast<double>(std::min(n, m));
  return ratio <= settings.max_length_ratio;
}

std::size_t band_width(std::size_t n, std::size_t m, const dtw_settings& settings) {
  const std::size_t longer = std::max(n, m), shorter = std::max<std::size_t>(1, std::min(n, m));
  if (settings.band_fraction >= 1.0) return longer;
  const auto w = static_cast<std::size_t>(std::ceil(settings.band_fraction * static_cast<double>(longer)));
  // At least one cell, and wide enough that a band over a stretched diagonal stays connected.
  const auto slope =
      static_cast<std::size_t>(std::ceil(static_cast<double>(longer) / static_cast<double>(shorter)));
  return std::max({w, std::size_t{1}, slope});
}

dtw_result dtw_reference(const series& x, const series& y, const dtw_settings& settings) {
  const std::size_t n = x.length(), m = y.length();
  if (x.dims != y.dims || !lengths_comparable(n, m, settings)) return {};
  const std::size_t w = band_width(n, m, settings);
  std::vector<double> cost(n * m, dtw_infinity);
  std::vector<std::size_t> len(n * m, 0);
  auto in_band = [&](std::size_t i, std::size_t j) {
    const band_range b = band_of_row(i, n, m, w);
    return j >= b.lo && j <= b.hi;
  };
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      if (!in_band(i, j)) continue;
      const double d = local_cost(&x.values[i * x.dims], &y.values[j * y.dims], x.dims);
      if (i == 0 && j == 0) {
        cost[0] = d;
        len[0] = 1;
        continue;
      }
      // eq (18): D(i, j) = d(x_i, y_j) + min{D(i-1, j), D(i, j-1), D(i-1, j-1)}
      double best = dtw_infinity;
      std::size_t best_len = 0;
      if (i > 0 && j > 0 && cost[(i - 1) * m + j - 1] < best) {
        best = cost[(i - 1) * m + j - 1];
        best_len = len[(i - 1) * m + j - 1];
      }
      if (i > 0 && cost[(i - 1) * m + j] < best) {
        best = cost[(i - 1) * m + j];
        best_len = len[(i - 1) * m + j];
      }
      if (j > 0 && cost[i * m + j - 1] < best) {
        best = cost[i * m + j - 1];
        best_len = len[i * m + j - 1];
      }
      if (best == dtw_infinity) continue;
      cost[i * m + j] = d + best;
      len[i * m + j] = best_len + 1;
    }
  }
  const double total = cost[n * m - 1];
  if (total == dtw_infinity) return {};
  // eq (19): DTW(X, Y) = (1/P) sum d(w_k)
  return {total / static_cast<double>(len[n * m - 1]), total, len[n * m - 1]};
}

dtw_result dtw_distance(const series& x, const series& y, const dtw_settings& settings,
                        double abandon_above) {
  const std::size_t n = x.length(), m = y.length(), dims = x.dims;
  if (x.dims != y.dims || !lengths_comparable(n, m, settings)) return {};
  const std::size_t w = band_width(n, m, settings);
  // Two rows indexed by j; only the band cells [lo, hi] of each are valid.
  thread_local std::vector<double> prev_cost, cur_cost;
  thread_local std::vector<std::size_t> prev_len, cur_len;
  prev_cost.resize(m);
  cur_cost.resize(m);
  prev_len.resize(m);
  cur_len.resize(m);
  std::size_t prev_lo = 1, prev_hi = 0;  // empty
  const double* xv = x.values.data();
  const double* yv = y.values.data();
  for (std::size_t i = 0; i < n; ++i) {
    const band_range b = band_of_row(i, n, m, w);
    const double* xi = xv + i * dims;
    double row_bound = dtw_infinity;
    for (std::size_t j = b.lo; j <= b.hi; ++j) {
      const double d = local_cost(xi, yv + j * dims, dims);
      double best = dtw_infinity;
      std::size_t best_len = 0;
      if (i == 0 && j == 0) {
        best = 0.0;
      } else {
        const bool up_ok = i > 0 && j >= prev_lo && j <= prev_hi;
        const bool diag_ok = i > 0 && j > 0 && j - 1 >= prev_lo && j - 1 <= prev_hi;
        if (diag_ok && prev_cost[j - 1] < best) {
          best = prev_cost[j - 1];
          best_len = prev_len[j - 1];
        }
        if (up_ok && prev_cost[j] < best) {
          best = prev_cost[j];
          best_len = prev_len[j];
        }
        if (j > b.lo && cur_cost[j - 1] < best) {
          best = cur_cost[j - 1];
          best_len = cur_len[j - 1];
        }
      }
      if (best == dtw_infinity) {
        cur_cost[j] = dtw_infinity;
        cur_len[j] = 0;
        continue;
      }
      cur_cost[j] = d + best;
      cur_len[j] = best_len + 1;
      // Any path through (i, j) ends with cost >= D(i, j) and length <= P(i, j) + the steps left.
      const double steps_left = static_cast<double>((n - 1 - i) + (m - 1 - j));
      row_bound = std::min(row_bound, cur_cost[j] / (static_cast<double>(cur_len[j]) + steps_left));
    }
    if (row_bound > abandon_above) return {};
    std::swap(prev_cost, cur_cost);
    std::swap(prev_len, cur_len);
    prev_lo = b.lo;
    prev_hi = b.hi;
  }
  if (prev_hi != m - 1 || prev_cost[m - 1] == dtw_infinity) return {};
  const double total = prev_cost[m - 1];
  const std::size_t p = prev_len[m - 1];
  return {total / static_cast<double>(p), total, p};
}

double lower_bound_kim(const series& x, const series& y) {
  const std::size_t n = x.length(), m = y.length();
  if (n == 0 || m == 0 || x.dims != y.dims) return dtw_infinity;
  const double first = local_cost(x.values.data(), y.values.data(), x.dims);
  if (n == 1 && m == 1) return first;
  const double last = local_cost(&x.values[(n - 1) * x.dims], &y.values[(m - 1) * y.dims], x.dims);
  return (first + last) / static_cast<double>(n + m - 1);
}

envelope make_envelope(const series& y, std::size_t query_length, const dtw_settings& settings) {
  envelope env;
  env.query_length = query_length;
  env.template_length = y.length();
  const std::size_t m = y.length(), dims = y.dims;
  env.upper = series(dims);
  env.lower = series(dims);
  if (m == 0 || query_length == 0) return env;
  env.upper.values.resize(query_length * dims);
  env.lower.values.resize(query_length * dims);
  const std::size_t w = band_width(query_length, m, settings);
  for (std::size_t i = 0; i < query_length; ++i) {
    const band_range b = band_of_row(i, query_length, m, w);
    double* up = &env.upper.values[i * dims];
    double* lo = &env.lower.values[i * dims];
    for (std::size_t d = 0; d < dims; ++d) {
      up[d] = -dtw_infinity;
      lo[d] = dtw_infinity;
    }
    for (std::size_t j = b.lo; j <= b.hi; ++j)
      for (std::size_t d = 0; d < dims; ++d) {
        up[d] = std::max(up[d], y.values[j * dims + d]);
        lo[d] = std::min(lo[d], y.values[j * dims + d]);
      }
  }
  return env;
}

double lower_bound_keogh(const series& x, const envelope& env) {
  const std::size_t n = x.length();
  if (n != env.query_length || x.dims != env.upper.dims || n == 0 || env.template_length == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    sum += box_distance(&x.values[i * x.dims], &env.lower.values[i * x.dims], &env.upper.values[i * x.dims],
                        x.dims);
  // Every row of x lies on the path, so the cost is at least sum, and P < n + m.
  return sum / static_cast<double>(n + env.template_length - 1);
}

open_end_matcher::open_end_matcher(const series* templ, const dtw_settings& settings)
    : templ_(templ), settings_(settings) {
  const std::size_t m = templ_->length();
  cost_.assign(m, dtw_infinity);
  next_cost_.assign(m, dtw_infinity);
  len_.assign(m, 0);
  next_len_.assign(m, 0);
}

open_end_result open_end_matcher::push(const double* row) {
  const std::size_t m = templ_->length(), dims = templ_->dims;
  open_end_result best_result;
  if (m == 0) return best_result;
  const std::size_t i = rows_++;
  const double r = std::max(1.0, settings_.max_length_ratio);
  const auto w =
      static_cast<std::size_t>(std::ceil(std::min(1.0, settings_.band_fraction) * static_cast<double>(m)));
  // Template rows reachable from live row i under the length-ratio guard, widened by the band.
  const double lo_d = std::floor(static_cast<double>(i + 1) / r) - 1.0 - static_cast<double>(w);
  const double hi_d = std::ceil(static_cast<double>(i + 1) * r) - 1.0 + static_cast<double>(w);
  const std::size_t lo = lo_d < 0 ? 0 : static_cast<std::size_t>(lo_d);
  const std::size_t hi = std::min(m - 1, static_cast<std::size_t>(hi_d));
  std::fill(next_cost_.begin(), next_cost_.end(), dtw_infinity);
  for (std::size_t j = lo; j <= hi && lo <= hi; ++j) {
    const double d = local_cost(row, &templ_->values[j * dims], dims);
    double best = dtw_infinity;
    std::size_t best_len = 0;
    if (i == 0 && j == 0) {
      best = 0.0;
    } else {
      if (i > 0 && j > 0 && cost_[j - 1] < best) {
        best = cost_[j - 1];
        best_len = len_[j - 1];
      }
      if (i > 0 && cost_[j] < best) {
        best = cost_[j];
        best_len = len_[j];
      }
      if (j > 0 && next_cost_[j - 1] < best) {
        best = next_cost_[j - 1];
        best_len = next_len_[j - 1];
      }
    }
    if (best == dtw_infinity) continue;
    next_cost_[j] = d + best;
    next_len_[j] = best_len + 1;
    const double normalised = next_cost_[j] / static_cast<double>(next_len_[j]);
    const double ratio = static_cast<double>(j + 1) / static_cast<double>(i + 1);
    if (ratio <= r && ratio >= 1.0 / r && normalised < best_result.distance) {
      best_result.distance = normalised;
      best_result.matched = j + 1;
    }
  }
  std::swap(cost_, next_cost_);
  std::swap(len_, next_len_);
  return best_result;
}

open_end_result dtw_open_end(const series& x, const series& y, const dtw_settings& settings) {
  open_end_matcher matcher(&y, settings);
  open_end_result result;
  for (std::size_t i = 0; i < x.length(); ++i) result = matcher.push(&x.values[i * x.dims]);
  return result;
}

}  // namespace marionette::recognizer
