#include "classifier.hpp"

#include <algorithm>

namespace marionette::recognizer {

classification classify(const std::vector<gesture_class>& classes, const series& query,
                        const classifier_settings& settings, long skip_class) {
  classification out;
  // The ratio test and template adaptation need the second-nearest class exactly.
  const bool second = settings.rank_second || (settings.null_class && settings.max_ratio < 1.0);
  const std::size_t keep = std::max<std::size_t>(second ? 2 : 1, settings.candidates);
  out.ranked = keep;
  std::vector<candidate> best(classes.size());
  for (std::size_t c = 0; c < classes.size(); ++c) {
    best[c].class_index = c;
    best[c].threshold = classes[c].threshold;
  }
  // The keep-th best class distance so far: a template that cannot beat both it and its own
  // class's best changes nothing reported.
  auto kth_best = [&]() {
    std::vector<double> d;
    for (const auto& b : best) d.push_back(b.distance);
    if (d.size() < keep) return dtw_infinity;
    std::nth_element(d.begin(), d.begin() + static_cast<long>(keep - 1), d.end());
    return d[keep - 1];
  };
  // Visit templates in order of their cheap bound, so good matches come first and tighten pruning.
  struct job {
    std::size_t c, e;
    double bound;
  };
  std::vector<job> jobs;
  for (std::size_t c = 0; c < classes.size(); ++c) {
    if (static_cast<long>(c) == skip_class) continue;
    for (std::size_t e : classes[c].templates) {
      const series& t = classes[c].examples[e].sample.features;
      if (!lengths_comparable(query.length(), t.length(), settings.dtw) || t.dims != query.dims) continue;
      jobs.push_back({c, e, settings.lower_bounds ? lower_bound_kim(query, t) : 0.0});
    }
  }
  std::sort(jobs.begin(), jobs.end(), [](const job& a, const job& b) { return a.bound < b.bound; });
  double kth = dtw_infinity;
  for (const job& j : jobs) {
    const double limit = std::min(best[j.c].distance, kth);
    if (settings.lower_bounds && j.bound >= limit) {
      ++out.pruned;
      continue;
    }
    const series& t = classes[j.c].examples[j.e].sample.features;
    if (settings.lower_bounds && std::isfinite(limit)) {
      const envelope env = make_envelope(t, query.length(), settings.dtw);
      if (lower_bound_keogh(query, env) >= limit) {
        ++out.pruned;
        continue;
      }
    }
    ++out.comparisons;
    const dtw_result r = dtw_distance(query, t, settings.dtw, settings.lower_bounds ? limit : dtw_infinity);
    if (r.distance < best[j.c].distance) {
      best[j.c].distance = r.distance;
      best[j.c].example_index = j.e;
      kth = kth_best();
    }
  }
  std::sort(best.begin(), best.end(), [](const candidate& a, const candidate& b) {
    if (a.distance != b.distance) return a.distance < b.distance;
    return a.class_index < b.class_index;
  });
  for (const auto& b : best) {
    if (!std::isfinite(b.distance) || out.candidates.size() >= keep) break;
    out.candidates.push_back(b);
  }
  // Closed set: the nearest template wins even when the length guard refused every pair; the
  // guard only saves work, so compare again without it and take the least bad.
  if (out.candidates.empty() && !settings.null_class && settings.dtw.max_length_ratio < dtw_infinity) {
    classifier_settings unguarded = settings;
    unguarded.dtw.max_length_ratio = dtw_infinity;
    classification retry = classify(classes, query, unguarded, skip_class);
    retry.comparisons += out.comparisons;
    retry.pruned += out.pruned;
    retry.unguarded = true;
    return retry;
  }
  if (!out.candidates.empty()) {
    const candidate& first = out.candidates.front();
    out.accepted = !settings.null_class || first.distance <= first.threshold;
    if (out.accepted && settings.null_class && settings.max_ratio < 1.0 && out.candidates.size() > 1)
      out.accepted = first.distance <= settings.max_ratio * out.candidates[1].distance;
  }
  return out;
}

std::optional<classification> reclassify(const classification& full, const classifier_settings& settings,
                                         long skip_class) {
  classification out;
  // Compared without the length guard, which a classification with the null class never does:
  // every class was refused.
  if (full.unguarded) return settings.null_class ? std::optional(out) : std::nullopt;
  // `full` holds its nearest classes in order, exactly, up to the count it ranked; when it holds
  // fewer, no other class was comparable at all.
  for (const candidate& c : full.candidates)
    if (static_cast<long>(c.class_index) != skip_class) out.candidates.push_back(c);
  const bool complete = full.candidates.size() < full.ranked;
  const std::size_t needed = settings.null_class && settings.max_ratio < 1.0 ? 2 : 1;
  if (!complete && out.candidates.size() < needed) return std::nullopt;
  if (out.candidates.empty()) return settings.null_class ? std::optional(out) : std::nullopt;
  const candidate& first = out.candidates.front();
  out.accepted = !settings.null_class || first.distance <= first.threshold;
  if (out.accepted && settings.null_class && settings.max_ratio < 1.0 && out.candidates.size() > 1)
    out.accepted = first.distance <= settings.max_ratio * out.candidates[1].distance;
  return out;
}

}  // namespace marionette::recognizer
