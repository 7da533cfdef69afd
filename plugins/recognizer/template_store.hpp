// The template store: gesture classes as JSON (the REST bodies and the persisted file), read and
// written atomically in the stage's data dir. Functions are pure except load/save; a store is
// not thread-safe (the stage uses it from the pipeline thread only).
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "gesture_class.hpp"

namespace marionette::recognizer {

// Valid class names: 1 to 64 of A-Z a-z 0-9 . _ - (they appear in URLs and file contents).
bool valid_class_name(const std::string& name);

nlohmann::json example_to_json(const gesture_example& e);
// Throws std::invalid_argument with the field's path ("examples[2].features") and the reason.
gesture_example example_from_json(const nlohmann::json& j, const std::string& path, std::size_t dims);

// `full`: with the examples' data (export); otherwise a summary.
nlohmann::json class_to_json(const gesture_class& c, bool full);
gesture_class class_from_json(const nlohmann::json& j, std::size_t dims);

// The whole set: {"version": 1, "dims": D, "classes": [...]}.
nlohmann::json store_to_json(const std::vector<gesture_class>& classes, std::size_t dims);
std::vector<gesture_class> store_from_json(const nlohmann::json& j, std::size_t dims);

// File I/O: missing file = empty set; save replaces the file atomically.
std::vector<gesture_class> load_store(const std::filesystem::path& file, std::size_t dims);
void save_store(const std::filesystem::path& file, const std::vector<gesture_class>& classes,
                std::size_t dims);

}  // namespace marionette::recognizer
