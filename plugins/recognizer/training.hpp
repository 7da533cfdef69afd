// Training of one gesture class (paper 4.2): template selection and rejection threshold. A class
// is trained from its own examples only, so adding or removing a class never retrains another.
// Pure functions; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "dtw.hpp"
#include "gesture_class.hpp"

namespace marionette::recognizer {

struct training_settings {
  // Templates per class: 1 (default, the paper's rule: the example with the minimum total
  // normalised distance to the other N-1), K (k-medoids), or 0 for all examples.
  std::size_t templates = 1;
  // Rejection threshold rule, from the distances D of each of the user's own examples to its
  // nearest other template:
  //   "paper"   mean(D) (the paper's rule; rejects about half of genuine gestures)
  //   "mean"    scale * mean(D) (default, scale 1.3: the best measured trade of genuine gestures
  //             kept and unknown ones rejected, docs/recognizer.md)
  //   "margin"  mean(D) + margin_k * sd(D)
  //   "scaled"  scale * max(mean(D) + sd(D), max(D))
  std::string threshold_rule = "mean";
  double margin_k = 3.0;
  double scale = 1.3;
  // Template adaptation: how many of a class's latest recognitions it keeps as extra templates, so
  // it follows the user's drift over a session (0: off; docs/recognizer.md measures it). The
  // user's own examples still choose the templates and set the threshold.
  std::size_t recent_examples = 5;
  // A recognition is adopted only when it is unambiguous: its class's distance at most this
  // fraction of the next class's. A gesture about as near two classes may belong to either, and
  // adopting it wrongly would pull its class toward the other.
  double adoption_ratio = 0.8;
  // Threshold of a class with one example (no distances to learn from); infinity accepts all.
  double single_example_threshold = dtw_infinity;
};

// Normalised DTW distances between every pair of examples (infinity where the guard refuses).
// `known`: distances already computed, by example id; a pair whose two ids it holds is not
// compared again.
std::vector<std::vector<double>> pairwise_distances(const std::vector<gesture_example>& examples,
                                                    const dtw_settings& dtw,
                                                    const gesture_class::distance_matrix& known = {});

// Step 1: template indices: the medoid, k medoids, or all.
std::vector<std::size_t> select_templates(const std::vector<std::vector<double>>& distances, std::size_t k);

// Step 2: D, the distance of each example to its nearest template other than itself (none for an
// example with no other template); with `examples`, of those examples only, and `which` gets the
// example each distance is for.
std::vector<double> nearest_template_distances(const std::vector<std::vector<double>>& distances,
                                               const std::vector<std::size_t>& templates);
std::vector<double> nearest_template_distances(const std::vector<std::vector<double>>& distances,
                                               const std::vector<std::size_t>& templates,
                                               const std::vector<std::size_t>& examples,
                                               std::vector<std::size_t>* which = nullptr);

// Step 3: the threshold from D by the rule.
double threshold_from_distances(const std::vector<double>& d, const training_settings& settings);

// All steps, on one class (keeps a fixed threshold). Reuses c.distances (see there). The user's
// own examples choose the templates and are the threshold's evidence; adapted examples join the
// templates only (they were accepted by that threshold, and the nearness of several similar recent
// gestures to one another would otherwise shrink it).
void train_class(gesture_class& c, const training_settings& settings, const dtw_settings& dtw);

// Whether template adaptation takes a recognition at `nearest` (its class's distance) when the next
// class lies at `next` (infinity when there is none).
bool worth_adopting(double nearest, double next, const training_settings& settings);
// The same for a recognition's ranked classes, nearest first (anything with a `distance`).
template <class Ranked>
bool worth_adopting(const Ranked& candidates, const training_settings& settings) {
  return !candidates.empty() &&
         worth_adopting(candidates[0].distance, candidates.size() > 1 ? candidates[1].distance : dtw_infinity,
                        settings);
}

// Drops c's oldest adapted examples beyond `keep` (a store kept with more than the setting allows,
// or adaptation turned off); true when it dropped any. Does not retrain.
bool keep_latest_adapted(gesture_class& c, std::size_t keep);

// Template adaptation: keeps `recognized`, a gesture just recognized as class c, as an example of
// c marked adapted, drops c's oldest adapted examples beyond settings.recent_examples, and
// retrains c alone. The user's own examples are never dropped, so a wrong adoption is forgotten
// after recent_examples more. Does nothing when recent_examples is 0.
void adopt_recognition(gesture_class& c, gesture_example recognized, const training_settings& settings,
                       const dtw_settings& dtw);

}  // namespace marionette::recognizer
