// The template store: gesture classes as JSON (the REST bodies and the persisted file), read and
// written atomically in the stage's data dir. Functions are pure except load/save; a store is
// not thread-safe (the stage uses it from the pipeline thread only).
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gesture_class.hpp"

namespace marionette::recognizer {

// Valid class names: 1 to 64 of A-Z a-z 0-9 . _ - (they appear in URLs and file contents).
bool valid_class_name(const std::string& name);

// The largest magnitude a stored number may have (features, offsets, scales, durations): far
// beyond any real gesture's, and far enough below overflow that sums of squares stay finite.
inline constexpr double max_stored_magnitude = 1e6;

nlohmann::json example_to_json(const gesture_example& e);
// Throws std::invalid_argument with the field's path ("examples[2].features") and the reason.
gesture_example example_from_json(const nlohmann::json& j, const std::string& path, std::size_t dims);

// `full`: with the examples' data (export); otherwise a summary.
nlohmann::json class_to_json(const gesture_class& c, bool full);
gesture_class class_from_json(const nlohmann::json& j, std::size_t dims);

// The whole set: {"version": 1, "dims": D, "classes": [...]}.
nlohmann::json store_to_json(const std::vector<gesture_class>& classes, std::size_t dims);
std::vector<gesture_class> store_from_json(const nlohmann::json& j, std::size_t dims);

// Reads a store's file: a missing file is an empty set; errors name the file and the field.
std::vector<gesture_class> load_store(const std::filesystem::path& file, std::size_t dims);

// What a store file held, read leniently: the classes that read, and for each part that did not
// (a class, or the whole file) what was wrong, naming the class and the field.
struct store_contents {
  std::vector<gesture_class> classes;
  std::vector<std::string> unreadable;
};
// A missing file is an empty set; a class that does not read is left out and reported, so one bad
// entry never costs the others.
store_contents read_store(const std::filesystem::path& file, std::size_t dims);

// The store's file as a stage keeps it, rewritten after every edit. An example never changes once
// made, so the JSON text of each one is kept between saves and an edit serialises only its new
// examples and the classes' short summaries: serialising the whole set again held the pipeline
// thread for milliseconds per hundred kilobytes of examples. Whoever replaces a class's examples
// calls forget() for the class first, since the new ones may reuse the old ids.
// Each example of c as the store's file holds it, by id (any thread: a pure function).
std::map<std::string, std::string> example_texts(const gesture_class& c);

class template_file {
 public:
  template_file() = default;  // no file: save() does nothing, text() still works
  template_file(std::filesystem::path path, std::size_t dims) : path_(std::move(path)), dims_(dims) {}

  const std::filesystem::path& path() const { return path_; }
  void forget(const std::string& class_name) { examples_.erase(class_name); }
  // A class's examples' stored texts, made elsewhere with example_texts(): replaces what was kept.
  void prime(const std::string& class_name, std::map<std::string, std::string> texts) {
    examples_[class_name] = std::move(texts);
  }
  void forget_all() { examples_.clear(); }

  // The whole set, equal as JSON to store_to_json(classes, dims); keeps only what it used.
  std::string text(const std::vector<gesture_class>& classes);
  // Replaces the file atomically with text(classes).
  void save(const std::vector<gesture_class>& classes);

 private:
  std::filesystem::path path_;
  std::size_t dims_ = 0;
  std::map<std::string, std::map<std::string, std::string>> examples_;  // class -> id -> JSON text
};

}  // namespace marionette::recognizer
