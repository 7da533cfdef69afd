#include "template_store.hpp"

#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace marionette::recognizer {

namespace {

[[noreturn]] void bad_field(const std::string& path, const std::string& why) {
  throw std::invalid_argument(path + ": " + why);
}

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

// A number within +-max_stored_magnitude (and >= `min`).
double bounded(const nlohmann::json& v, const std::string& path, double min = -max_stored_magnitude) {
  if (!v.is_number()) bad_field(path, "must be a number");
  const double x = v.get<double>();
  if (!(x >= min && x <= max_stored_magnitude))
    bad_field(path, min == 0.0 ? "must be a number from 0 to 1e6" : "must be a number from -1e6 to 1e6");
  return x;
}

double number_field(const nlohmann::json& j, const char* key, const std::string& path, double fallback,
                    double min = -max_stored_magnitude) {
  if (!j.contains(key) || j.at(key).is_null()) return fallback;
  return bounded(j.at(key), path + "." + key, min);
}

std::vector<double> vector_field(const nlohmann::json& j, const char* key, const std::string& path,
                                 std::size_t size) {
  std::vector<double> out;
  if (!j.contains(key)) return out;
  const auto& v = j.at(key);
  if (!v.is_array() || v.size() != size)
    bad_field(path + "." + key, "must be an array of " + std::to_string(size) + " numbers");
  for (const auto& x : v) {
    if (!x.is_number()) bad_field(path + "." + key, "must hold numbers only");
    out.push_back(bounded(x, path + "." + key));
  }
  return out;
}

}  // namespace

bool valid_class_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

nlohmann::json example_to_json(const gesture_example& e) {
  const auto& s = e.sample;
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t i = 0; i < s.features.length(); ++i) {
    const auto r = s.features.row(i);
    rows.push_back(std::vector<double>(r.begin(), r.end()));
  }
  nlohmann::json orientation = nullptr;
  if (known(s.orientation)) orientation = {s.orientation[0], s.orientation[1], s.orientation[2]};
  nlohmann::json out = {{"id", e.id},
                        {"duration", s.duration},
                        {"amplitude", number_or_null(s.amplitude)},
                        {"orientation", orientation},
                        {"sub_segments", s.sub_segments},
                        {"lead", s.lead},
                        {"trail", s.trail},
                        {"t", s.features.t},
                        {"features", rows},
                        {"offset", s.offset},
                        {"scale", s.scale}};
  if (e.adapted) out["adapted"] = true;  // only then: stores without adaptation keep their text
  return out;
}

gesture_example example_from_json(const nlohmann::json& j, const std::string& path, std::size_t dims) {
  if (!j.is_object()) bad_field(path, "must be an object");
  gesture_example e;
  if (j.contains("id")) {
    if (!j.at("id").is_string() || j.at("id").get<std::string>().empty())
      bad_field(path + ".id", "must be a non-empty string");
    e.id = j.at("id").get<std::string>();
  }
  if (!j.contains("features")) bad_field(path + ".features", "is required");
  const auto& rows = j.at("features");
  if (!rows.is_array() || rows.size() < 2)
    bad_field(path + ".features", "must be an array of at least 2 rows");
  gesture_sample& s = e.sample;
  s.features = series(dims);
  std::vector<double> row(dims);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const std::string rp = path + ".features[" + std::to_string(i) + "]";
    if (!r.is_array() || r.size() != dims)
      bad_field(rp, "must be an array of " + std::to_string(dims) + " numbers");
    for (std::size_t d = 0; d < dims; ++d) {
      if (!r[d].is_number()) bad_field(rp, "must hold numbers only");
      row[d] = r[d].get<double>();
      if (!(std::fabs(row[d]) <= max_stored_magnitude)) bad_field(rp, "must hold numbers from -1e6 to 1e6");
    }
    s.features.values.insert(s.features.values.end(), row.begin(), row.end());
  }
  if (j.contains("t")) {
    s.features.t = vector_field(j, "t", path, rows.size());
    for (std::size_t i = 1; i < s.features.t.size(); ++i)
      if (s.features.t[i] < s.features.t[i - 1]) bad_field(path + ".t", "must not decrease");
  } else {
    const double duration = number_field(j, "duration", path, 0.0, 0.0);
    for (std::size_t i = 0; i < rows.size(); ++i)
      s.features.t.push_back(duration * static_cast<double>(i) / static_cast<double>(rows.size() - 1));
  }
  set_padding(s, number_field(j, "lead", path, 0.0, 0.0), number_field(j, "trail", path, 0.0, 0.0));
  s.amplitude = number_field(j, "amplitude", path, not_a_number);
  if (j.contains("orientation") && !j.at("orientation").is_null()) {
    const auto o = vector_field(j, "orientation", path, 3);
    s.orientation = {o[0], o[1], o[2]};
  }
  if (j.contains("sub_segments")) {
    if (!j.at("sub_segments").is_number_unsigned())
      bad_field(path + ".sub_segments", "must be a positive integer");
    s.sub_segments = j.at("sub_segments").get<unsigned>();
  }
  s.offset = vector_field(j, "offset", path, dims);
  s.scale = vector_field(j, "scale", path, dims);
  if (s.offset.empty()) s.offset.assign(dims, 0.0);
  if (s.scale.empty()) s.scale.assign(dims, 1.0);
  if (j.contains("adapted")) {
    if (!j.at("adapted").is_boolean()) bad_field(path + ".adapted", "must be true or false");
    e.adapted = j.at("adapted").get<bool>();
  }
  return e;
}

nlohmann::json class_to_json(const gesture_class& c, bool full) {
  nlohmann::json templates = nlohmann::json::array();
  for (std::size_t t : c.templates) templates.push_back(c.examples[t].id);
  nlohmann::json j{{"name", c.name},
                   {"threshold", number_or_null(c.threshold)},
                   {"threshold_rule", c.threshold_fixed ? "fixed" : c.threshold_rule},
                   {"templates", templates},
                   {"example_count", c.examples.size()},
                   {"training_distances", c.training_distances}};
  nlohmann::json adapted = nlohmann::json::array();
  for (const auto& e : c.examples)
    if (e.adapted) adapted.push_back(e.id);
  j["adapted_examples"] = adapted;
  // The same distances by example id, for a client that shows each example against the threshold.
  nlohmann::json by_example = nlohmann::json::object();
  for (std::size_t k = 0; k < c.training_examples.size() && k < c.training_distances.size(); ++k)
    by_example[c.examples[c.training_examples[k]].id] = c.training_distances[k];
  j["example_distances"] = by_example;
  if (full) {
    nlohmann::json examples = nlohmann::json::array();
    for (const auto& e : c.examples) examples.push_back(example_to_json(e));
    j["examples"] = examples;
  } else {
    nlohmann::json ids = nlohmann::json::array();
    for (const auto& e : c.examples) ids.push_back(e.id);
    j["examples"] = ids;
  }
  return j;
}

gesture_class class_from_json(const nlohmann::json& j, std::size_t dims) {
  if (!j.is_object()) bad_field("template", "must be an object");
  gesture_class c;
  if (!j.contains("name") || !j.at("name").is_string()) bad_field("name", "is required (a string)");
  c.name = j.at("name").get<std::string>();
  if (!valid_class_name(c.name)) bad_field("name", "must be 1 to 64 characters of A-Z a-z 0-9 . _ -");
  if (!j.contains("examples") || !j.at("examples").is_array() || j.at("examples").empty())
    bad_field("examples", "must be a non-empty array");
  const auto& ex = j.at("examples");
  for (std::size_t i = 0; i < ex.size(); ++i) {
    gesture_example e = example_from_json(ex[i], "examples[" + std::to_string(i) + "]", dims);
    if (e.id.empty()) e.id = "e" + std::to_string(i + 1);
    for (const auto& other : c.examples)
      if (other.id == e.id)
        bad_field("examples[" + std::to_string(i) + "].id", "duplicate id \"" + e.id + "\"");
    c.examples.push_back(std::move(e));
  }
  if (j.contains("threshold") && !j.at("threshold").is_null()) {
    c.threshold = bounded(j.at("threshold"), "threshold", 0.0);
    c.threshold_fixed = !j.contains("threshold_rule") || j.at("threshold_rule") == "fixed";
    if (j.contains("threshold_rule") && j.at("threshold_rule").is_string())
      c.threshold_rule = j.at("threshold_rule").get<std::string>();
  }
  if (j.contains("templates") && j.at("templates").is_array()) {
    for (const auto& id : j.at("templates")) {
      bool found = false;
      for (std::size_t k = 0; k < c.examples.size() && id.is_string(); ++k)
        if (c.examples[k].id == id.get<std::string>()) {
          c.templates.push_back(k);
          found = true;
        }
      if (!found) bad_field("templates", "names an unknown example " + sdk::describe_json(id));
    }
  }
  return c;
}

nlohmann::json store_to_json(const std::vector<gesture_class>& classes, std::size_t dims) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& c : classes) list.push_back(class_to_json(c, true));
  return {{"version", 1}, {"dims", dims}, {"classes", list}};
}

std::vector<gesture_class> store_from_json(const nlohmann::json& j, std::size_t dims) {
  if (!j.is_object() || !j.contains("classes") || !j.at("classes").is_array())
    bad_field("classes", "must be an array");
  if (j.contains("dims") && j.at("dims") != dims)
    bad_field("dims", "the set has " + sdk::describe_json(j.at("dims")) +
                          " feature dimensions, this recognizer " + std::to_string(dims));
  std::vector<gesture_class> out;
  const auto& list = j.at("classes");
  for (std::size_t i = 0; i < list.size(); ++i) {
    try {
      gesture_class c = class_from_json(list[i], dims);
      for (const auto& other : out)
        if (other.name == c.name) bad_field("name", "duplicate class \"" + c.name + "\"");
      out.push_back(std::move(c));
    } catch (const std::invalid_argument& e) {
      bad_field("classes[" + std::to_string(i) + "]", e.what());
    }
  }
  return out;
}

std::vector<gesture_class> load_store(const std::filesystem::path& file, std::size_t dims) {
  std::ifstream in(file);
  if (!in) return {};
  std::stringstream text;
  text << in.rdbuf();
  try {
    return store_from_json(sdk::parse_json(text.str()), dims);
  } catch (const std::exception& e) {  // parse_error, json_too_deep, invalid_argument
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

store_contents read_store(const std::filesystem::path& file, std::size_t dims) {
  store_contents out;
  std::ifstream in(file);
  if (!in) return out;
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc;
  try {
    doc = sdk::parse_json(text.str());
    if (!doc.is_object() || !doc.contains("classes") || !doc.at("classes").is_array())
      bad_field("classes", "must be an array");
    if (doc.contains("dims") && doc.at("dims") != dims)
      bad_field("dims", "the set has " + sdk::describe_json(doc.at("dims")) +
                            " feature dimensions, this recognizer " + std::to_string(dims));
  } catch (const std::exception& e) {
    out.unreadable.push_back(e.what());
    return out;
  }
  const auto& list = doc.at("classes");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& item = list[i];
    std::string where = "classes[" + std::to_string(i) + "]";
    if (item.is_object() && item.contains("name") && item.at("name").is_string())
      where += " (" + sdk::describe_json(item.at("name")) + ")";
    try {
      gesture_class c = class_from_json(item, dims);
      for (const auto& other : out.classes)
        if (other.name == c.name) bad_field("name", "duplicate class \"" + c.name + "\"");
      out.classes.push_back(std::move(c));
    } catch (const std::exception& e) {
      out.unreadable.push_back(where + ": " + e.what());
    }
  }
  return out;
}

std::map<std::string, std::string> example_texts(const gesture_class& c) {
  std::map<std::string, std::string> out;
  for (const gesture_example& e : c.examples) out.emplace(e.id, example_to_json(e).dump());
  return out;
}

std::string template_file::text(const std::vector<gesture_class>& classes) {
  decltype(examples_) kept;
  std::string out = nlohmann::json{{"version", 1}, {"dims", dims_}}.dump();
  out.pop_back();  // the closing brace: "classes" follows
  out += R"(,"classes":[)";
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const gesture_class& c = classes[i];
    nlohmann::json summary = class_to_json(c, false);
    summary.erase("examples");
    if (i > 0) out += ',';
    out += summary.dump();
    out.pop_back();
    out += R"(,"examples":[)";
    auto& cached = examples_[c.name];
    auto& keep = kept[c.name];
    for (std::size_t k = 0; k < c.examples.size(); ++k) {
      const gesture_example& e = c.examples[k];
      // Moved over node by node, so that a throw half-way leaves no emptied entry behind.
      auto node = cached.extract(e.id);
      auto& example = node ? keep.insert(std::move(node)).position->second
                           : keep.insert_or_assign(e.id, example_to_json(e).dump()).first->second;
      if (k > 0) out += ',';
      out += example;
    }
    out += "]}";
  }
  out += "]}";
  examples_ = std::move(kept);
  return out;
}

void template_file::save(const std::vector<gesture_class>& classes) {
  if (path_.empty()) return;
  sdk::write_file_atomically(path_, text(classes));
}

}  // namespace marionette::recognizer
