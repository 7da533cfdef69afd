#include "training.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <string_view>
#include <unordered_map>

namespace marionette::recognizer {

namespace {

// Distances used by selection: an incomparable pair counts as very far, not as infinity, so sums
// stay ordered.
double finite_or_far(double d) { return std::isfinite(d) ? d : 1e12; }

double total_cost(const std::vector<std::vector<double>>& dist, const std::vector<std::size_t>& medoids) {
  double total = 0.0;
  for (std::size_t e = 0; e < dist.size(); ++e) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t m : medoids) best = std::min(best, e == m ? 0.0 : finite_or_far(dist[e][m]));
    total += best;
  }
  return total;
}

}  // namespace

std::vector<std::vector<double>> pairwise_distances(const std::vector<gesture_example>& examples,
                                                    const dtw_settings& dtw,
                                                    const gesture_class::distance_matrix& known) {
  const std::size_t n = examples.size();
  // Where each example's row is in `known`, if it has one.
  std::unordered_map<std::string_view, std::size_t> known_row;
  for (std::size_t k = 0; k < known.ids.size() && k < known.values.size(); ++k) known_row[known.ids[k]] = k;
  std::vector<std::size_t> row(n, known.ids.size());
  for (std::size_t i = 0; i < n; ++i)
    if (auto it = known_row.find(examples[i].id); it != known_row.end()) row[i] = it->second;
  std::vector<std::vector<double>> d(n, std::vector<double>(n, 0.0));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      d[i][j] = d[j][i] =
          row[i] < known.ids.size() && row[j] < known.ids.size()
              ? known.values[row[i]][row[j]]
              : dtw_distance(examples[i].sample.features, examples[j].sample.features, dtw).distance;
  return d;
}

std::vector<std::size_t> select_templates(const std::vector<std::vector<double>>& dist, std::size_t k) {
  const std::size_t n = dist.size();
  if (n == 0) return {};
  if (k == 0 || k >= n) {
    std::vector<std::size_t> all(n);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  // BUILD: start from the medoid (the paper's template), add the example that lowers the total
  // distance most, until k.
  std::vector<std::size_t> medoids;
  while (medoids.size() < k) {
    std::size_t best = n;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t c = 0; c < n; ++c) {
      if (std::find(medoids.begin(), medoids.end(), c) != medoids.end()) continue;
      auto trial = medoids;
      trial.push_back(c);
      const double cost = total_cost(dist, trial);
      if (cost < best_cost) {
        best_cost = cost;
        best = c;
      }
    }
    medoids.push_back(best);
  }
  // SWAP: replace a medoid by a non-medoid while that lowers the total (k-medoids).
  if (k > 1) {
    bool improved = true;
    for (int round = 0; improved && round < 20; ++round) {
      improved = false;
      double current = total_cost(dist, medoids);
      for (std::size_t mi = 0; mi < medoids.size(); ++mi)
        for (std::size_t c = 0; c < n; ++c) {
          if (std::find(medoids.begin(), medoids.end(), c) != medoids.end()) continue;
          auto trial = medoids;
          trial[mi] = c;
          const double cost = total_cost(dist, trial);
          if (cost + 1e-12 < current) {
            medoids = trial;
            current = cost;
            improved = true;
          }
        }
    }
  }
  std::sort(medoids.begin(), medoids.end());
  return medoids;
}

std::vector<double> nearest_template_distances(const std::vector<std::vector<double>>& dist,
                                               const std::vector<std::size_t>& templates) {
  std::vector<std::size_t> all(dist.size());
  std::iota(all.begin(), all.end(), 0);
  return nearest_template_distances(dist, templates, all);
}

std::vector<double> nearest_template_distances(const std::vector<std::vector<double>>& dist,
                                               const std::vector<std::size_t>& templates,
                                               const std::vector<std::size_t>& examples,
                                               std::vector<std::size_t>* which) {
  std::vector<double> out;
  if (which) which->clear();
  for (std::size_t e : examples) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t t : templates)
      if (t != e) best = std::min(best, dist[e][t]);
    if (std::isfinite(best)) {
      out.push_back(best);
      if (which) which->push_back(e);
    }
  }
  return out;
}

double threshold_from_distances(const std::vector<double>& d, const training_settings& settings) {
  if (d.empty()) return settings.single_example_threshold;
  const double n = static_cast<double>(d.size());
  const double mean = std::accumulate(d.begin(), d.end(), 0.0) / n;
  double var = 0.0;
  for (double x : d) var += (x - mean) * (x - mean);
  const double sd = d.size() > 1 ? std::sqrt(var / (n - 1.0)) : 0.0;
  const double max = *std::max_element(d.begin(), d.end());
  if (settings.threshold_rule == "paper") return mean;
  if (settings.threshold_rule == "margin") return mean + settings.margin_k * sd;
  if (settings.threshold_rule == "mean") return settings.scale * mean;
  return settings.scale * std::max(mean + sd, max);
}

void train_class(gesture_class& c, const training_settings& settings, const dtw_settings& dtw) {
  static std::atomic<std::uint64_t> revisions{0};
  c.revision = ++revisions;
  auto& known = c.distances;
  known.values = pairwise_distances(c.examples, dtw, known);
  known.ids.clear();
  for (const auto& e : c.examples) known.ids.push_back(e.id);
  const auto& dist = known.values;
  std::vector<std::size_t> own, adapted;
  for (std::size_t i = 0; i < c.examples.size(); ++i) (c.examples[i].adapted ? adapted : own).push_back(i);
  if (own.empty()) std::swap(own, adapted);  // a class of adapted examples alone (an import) learns from them
  std::vector<std::vector<double>> own_dist(own.size(), std::vector<double>(own.size()));
  for (std::size_t a = 0; a < own.size(); ++a)
    for (std::size_t b = 0; b < own.size(); ++b) own_dist[a][b] = dist[own[a]][own[b]];
  c.templates = adapted;
  for (std::size_t t : select_templates(own_dist, settings.templates)) c.templates.push_back(own[t]);
  std::sort(c.templates.begin(), c.templates.end());
  c.training_distances.clear();
  c.training_examples.clear();
  // One example of the user's has no spread to learn a threshold from, whatever was adopted since.
  if (own.size() > 1)
    c.training_distances = nearest_template_distances(dist, c.templates, own, &c.training_examples);
  if (!c.threshold_fixed) {
    c.threshold = threshold_from_distances(c.training_distances, settings);
    c.threshold_rule = settings.threshold_rule;
  }
}

bool worth_adopting(double nearest, double next, const training_settings& settings) {
  return settings.recent_examples > 0 && (!std::isfinite(next) || nearest <= settings.adoption_ratio * next);
}

bool keep_latest_adapted(gesture_class& c, std::size_t keep) {
  auto adapted = static_cast<std::size_t>(std::count_if(c.examples.begin(), c.examples.end(),
                                                        [](const gesture_example& e) { return e.adapted; }));
  const bool dropping = adapted > keep;
  for (auto it = c.examples.begin(); adapted > keep && it != c.examples.end();) {
    if (it->adapted) {
      it = c.examples.erase(it);
      --adapted;
    } else {
      ++it;
    }
  }
  return dropping;
}

void adopt_recognition(gesture_class& c, gesture_example recognized, const training_settings& settings,
                       const dtw_settings& dtw) {
  if (settings.recent_examples == 0) return;
  recognized.adapted = true;
  c.examples.push_back(std::move(recognized));
  keep_latest_adapted(c, settings.recent_examples);
  train_class(c, settings, dtw);
}

}  // namespace marionette::recognizer
