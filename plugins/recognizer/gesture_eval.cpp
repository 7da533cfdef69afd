#include "gesture_eval.hpp"

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <marionette/atomic_file.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "classifier.hpp"
#include "gesture_csv.hpp"
#include "recording_preparation.hpp"
#include "settings.hpp"
#include "training.hpp"

namespace marionette::recognizer {

namespace {

struct bad_input : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One train/test fold: recording indices per role.
struct fold {
  std::vector<std::size_t> train, test;
};

std::string group_key(const labelled_recording& r, const std::vector<std::string>& group) {
  std::string k;
  for (const auto& c : group) k += r.key(c) + '\x1f';
  return k;
}

// The first n recordings of each gesture among `members`, ordered by session then repetition.
std::vector<std::size_t> first_per_gesture(const labelled_file& file, std::vector<std::size_t> members,
                                           int n) {
  std::stable_sort(members.begin(), members.end(), [&](std::size_t a, std::size_t b) {
    const auto& ra = file.recordings[a];
    const auto& rb = file.recordings[b];
    if (ra.key("session") != rb.key("session")) return ra.key("session") < rb.key("session");
    return ra.repetition < rb.repetition;
  });
  std::map<std::string, int> taken;
  std::vector<std::size_t> out;
  for (std::size_t i : members)
    if (taken[file.recordings[i].gesture]++ < n) out.push_back(i);
  return out;
}

std::vector<fold> make_folds(const labelled_file& file, const gesture_eval_options& o) {
  std::vector<fold> folds;
  const std::size_t n = file.recordings.size();
  if (o.protocol == "split") {
    fold f;
    for (std::size_t i = 0; i < n; ++i) {
      const auto s = file.recordings[i].key("split");
      if (s == "train")
        f.train.push_back(i);
      else if (s == "test")
        f.test.push_back(i);
    }
    if (f.train.empty() || f.test.empty())
      throw bad_input("--protocol split needs a split column with train and test rows");
    folds.push_back(f);
    return folds;
  }
  std::vector<std::string> group = o.group.empty() ? std::vector<std::string>{"user"} : o.group;
  for (const auto& g : group)
    if (g != "user" && g != "session" && g != "split")
      throw bad_input("--group: unknown column \"" + g + "\" (use user, session or split)");
  if (o.train < 1) throw bad_input("--train must be at least 1");
  std::map<std::string, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < n; ++i) groups[group_key(file.recordings[i], group)].push_back(i);
  if (o.protocol == "within") {
    for (const auto& [k, members] : groups) {
      fold f;
      f.train = first_per_gesture(file, members, o.train);
      const std::set<std::size_t> tr(f.train.begin(), f.train.end());
      for (std::size_t i : members)
        if (!tr.count(i)) f.test.push_back(i);
      folds.push_back(f);
    }
    return folds;
  }
  if (o.protocol == "leave-one-out") {
    if (groups.size() < 2) throw bad_input("--protocol leave-one-out needs at least two groups");
    for (const auto& [k, members] : groups) {
      fold f;
      f.test = members;
      for (const auto& [k2, others] : groups)
        if (k2 != k)
          for (std::size_t i : first_per_gesture(file, others, o.train)) f.train.push_back(i);
      folds.push_back(f);
    }
    return folds;
  }
  throw bad_input("--protocol: unknown protocol \"" + o.protocol + "\" (use split, within or leave-one-out)");
}

nlohmann::json finite_or_null(const vec3& v) {
  nlohmann::json out = nlohmann::json::array();
  for (double x : v) out.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
  return out;
}

// The recordings as the segmenter cut them (from the fused frames with --fusion), raw channels.
void write_cut(const labelled_file& file, const segmentation_settings& s, const std::string& path) {
  labelled_file cut = file;
  for (auto& r : cut.recordings) r.frames = gesture_frames(r.frames, s);
  std::ostringstream text;
  write_labelled_csv(text, cut);
  try {
    sdk::write_file_atomically(path, text.str());
  } catch (const sdk::storage_error&) {
    throw bad_input("--cut: cannot write " + path);
  }
}

}  // namespace

int run_gesture_eval(const gesture_eval_options& o, std::ostream& out, std::ostream& err) {
  try {
    nlohmann::json params;
    try {
      params = nlohmann::json::parse(o.params_json);
    } catch (const nlohmann::json::parse_error& e) {
      throw bad_input(std::string("--params: invalid JSON: ") + e.what());
    }
    recognizer_settings settings;
    try {
      settings = parse_settings(params);
    } catch (const std::invalid_argument& e) {
      throw bad_input(std::string("--params: ") + e.what());
    }
    if (o.templates == "all") {
      settings.training.templates = 0;
    } else {
      std::size_t pos = 0;
      long k = 0;
      try {
        k = std::stol(o.templates, &pos);
      } catch (...) {
        pos = 0;
      }
      if (pos != o.templates.size() || k < 1)
        throw bad_input("--templates must be a positive count or \"all\"");
      settings.training.templates = static_cast<std::size_t>(k);
    }
    settings.classifier.null_class = !o.closed_set;
    if (o.csv.empty()) throw bad_input("--csv is required");

    labelled_file file;
    try {
      file = read_labelled_csv(o.csv);
    } catch (const std::runtime_error& e) {
      throw bad_input(e.what());
    }
    if (o.fusion && !(file.has_accel && file.has_gyro))
      throw bad_input("--fusion needs gyroscope and accelerometer columns (gx,gy,gz and ax,ay,az)");

    const bool explicit_channels = params.contains("features") && params["features"].contains("channels");
    if (o.presegmented) settings.segmentation.mode = "off";
    preparation prep = prepare_recordings(file, settings, o.fusion, explicit_channels);
    if (!o.cut_csv.empty()) write_cut(file, settings.segmentation, o.cut_csv);
    const auto folds = make_folds(file, o);

    // Classes in order of first appearance.
    std::vector<std::string> names;
    for (const auto& r : file.recordings)
      if (std::find(names.begin(), names.end(), r.gesture) == names.end()) names.push_back(r.gesture);
    const std::size_t nc = names.size();
    std::vector<std::vector<long>> confusion(nc, std::vector<long>(nc + 1, 0));
    long tested = 0, correct = 0, rejected = 0, unknown_tested = 0, unknown_rejected = 0, adopted = 0;
    std::size_t comparisons = 0;
    double seconds = 0.0;
    nlohmann::json details = nlohmann::json::array();
    auto ranked = [&](const classification& r, const std::vector<std::size_t>& class_of) {
      nlohmann::json out = nlohmann::json::array();
      for (const auto& c : r.candidates)
        out.push_back({{"class", names[class_of[c.class_index]]},
                       {"distance", c.distance},
                       {"threshold", c.threshold}});
      return out;
    };

    for (const fold& f : folds) {
      std::vector<gesture_class> classes(nc);
      for (std::size_t c = 0; c < nc; ++c) classes[c].name = names[c];
      for (std::size_t i : f.train) {
        const auto c = static_cast<std::size_t>(
            std::find(names.begin(), names.end(), file.recordings[i].gesture) - names.begin());
        classes[c].examples.push_back({fmt::format("r{}", i), prep.samples[i]});
      }
      std::vector<gesture_class> trained;
      std::vector<std::size_t> class_of_trained;
      for (std::size_t c = 0; c < nc; ++c) {
        if (classes[c].examples.empty()) continue;
        train_class(classes[c], settings.training, settings.dtw);
        trained.push_back(classes[c]);
        class_of_trained.push_back(c);
      }
      // Tested in the order a session makes them (by session, then repetition, the gestures taking
      // turns), which matters once template adaptation learns from each recognition.
      std::vector<std::size_t> order = f.test;
      std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        const auto& ra = file.recordings[a];
        const auto& rb = file.recordings[b];
        if (ra.key("session") != rb.key("session")) return ra.key("session") < rb.key("session");
        return ra.repetition < rb.repetition;
      });
      for (std::size_t i : order) {
        const auto actual = static_cast<std::size_t>(
            std::find(names.begin(), names.end(), file.recordings[i].gesture) - names.begin());
        const auto t0 = std::chrono::steady_clock::now();
        const classification r = classify(trained, prep.samples[i].features, settings.classifier);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        comparisons += r.comparisons + r.pruned;
        ++tested;
        std::size_t col = nc;
        if (r.accepted && !r.candidates.empty()) col = class_of_trained[r.candidates.front().class_index];
        ++confusion[actual][col];
        if (col == nc) ++rejected;
        if (col == actual) ++correct;
        // The same recording asked again (without its class, or with the null class): read off
        // the first answer where it ranks enough classes, else searched again.
        auto again = [&](const classifier_settings& s, long skip) {
          if (auto known = reclassify(r, s, skip)) return *known;
          return classify(trained, prep.samples[i].features, s, skip);
        };
        nlohmann::json detail;
        if (o.details) {
          const auto& rec = file.recordings[i];
          detail = {{"gesture", rec.gesture},
                    {"user", rec.key("user")},
                    {"session", rec.key("session")},
                    {"repetition", rec.key("repetition")},
                    {"predicted", col == nc ? nlohmann::json(nullptr) : nlohmann::json(names[col])},
                    {"duration", prep.samples[i].duration},
                    {"amplitude", prep.samples[i].amplitude},
                    {"orientation", finite_or_null(prep.samples[i].orientation)},
                    {"nearest", ranked(r, class_of_trained)}};
        }
        if (o.open_set) {
          long skip = -1;
          for (std::size_t k = 0; k < class_of_trained.size(); ++k)
            if (class_of_trained[k] == actual) skip = static_cast<long>(k);
          classifier_settings open = settings.classifier;
          open.null_class = true;
          const classification u = again(open, skip);
          ++unknown_tested;
          if (!u.accepted) ++unknown_rejected;
          if (o.details)
            detail["without_its_class"] =
                u.accepted ? nlohmann::json(names[class_of_trained[u.candidates.front().class_index]])
                           : nlohmann::json(nullptr);
        }
        if (o.details) details.push_back(std::move(detail));
        if (settings.training.recent_examples > 0) {
          // As the live stage does: what the null class accepts joins the class it was taken for.
          const classification a = settings.classifier.null_class ? r : [&] {
            classifier_settings live = settings.classifier;
            live.null_class = true;
            return again(live, -1);
          }();
          if (a.accepted && worth_adopting(a.candidates, settings.training)) {
            adopt_recognition(trained[a.candidates.front().class_index],
                              {fmt::format("a{}", i), prep.samples[i]}, settings.training, settings.dtw);
            ++adopted;
          }
        }
      }
    }
    if (tested == 0) throw bad_input("no test recordings for this protocol");
    const double accuracy = static_cast<double>(correct) / static_cast<double>(tested);
    const double cps = seconds > 0 ? static_cast<double>(comparisons) / seconds : 0.0;

    if (o.json) {
      nlohmann::json conf = nlohmann::json::object();
      for (std::size_t a = 0; a < nc; ++a) {
        nlohmann::json row = nlohmann::json::object();
        for (std::size_t p = 0; p < nc; ++p) row[names[p]] = confusion[a][p];
        row["null"] = confusion[a][nc];
        conf[names[a]] = row;
      }
      nlohmann::json j{{"accuracy", accuracy},
                       {"tested", tested},
                       {"classes", names},
                       {"confusion", conf},
                       {"rejected", rejected},
                       {"comparisons_per_second", cps},
                       {"features", prep.feature_names},
                       {"segmented", prep.segmented}};
      if (settings.training.recent_examples > 0) j["adopted"] = adopted;
      if (o.details) j["recordings"] = std::move(details);
      if (o.open_set)
        j["unknown_rejected"] =
            unknown_tested ? static_cast<double>(unknown_rejected) / static_cast<double>(unknown_tested)
                           : 0.0;
      out << j.dump() << "\n";
    } else {
      // A confusion table like the paper's Table 1: rows actual, columns recognized, as fractions.
      std::size_t width = 6;
      for (const auto& nm : names) width = std::max(width, nm.size() + 1);
      out << fmt::format("{:<{}}", "", width);
      for (const auto& nm : names) out << fmt::format("{:>{}}", nm, width);
      out << fmt::format("{:>{}}\n", "null", width);
      for (std::size_t a = 0; a < nc; ++a) {
        long row_total = 0;
        for (long v : confusion[a]) row_total += v;
        out << fmt::format("{:<{}}", names[a], width);
        for (std::size_t p = 0; p <= nc; ++p)
          out << fmt::format(
              "{:>{}.2f}",
              row_total ? static_cast<double>(confusion[a][p]) / static_cast<double>(row_total) : 0.0, width);
        out << "\n";
      }
      out << fmt::format("accuracy {:.2f}% ({} of {}), rejected {}", 100.0 * accuracy, correct, tested,
                         rejected);
      if (o.open_set)
        out << fmt::format(", unknown rejected {:.2f}% ({} of {})",
                           unknown_tested ? 100.0 * static_cast<double>(unknown_rejected) /
                                                static_cast<double>(unknown_tested)
                                          : 0.0,
                           unknown_rejected, unknown_tested);
      if (settings.training.recent_examples > 0) out << fmt::format(", {} recognitions adopted", adopted);
      out << fmt::format(", {:.0f} comparisons/s\n", cps);
    }
    return 0;
  } catch (const bad_input& e) {
    err << "gesture-eval: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace marionette::recognizer
