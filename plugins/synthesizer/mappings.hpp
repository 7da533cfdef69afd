// Gesture-to-motion mappings (paper 5.1): a gesture class linked to a clip, candidate joints or
// groups, an editing operation with its alpha, and which variation features modulate what.
// A mapping in "puppetry" mode drives its joints directly from the hand's orientation instead.
// The store persists every change atomically as <data_dir>/mappings.json, through a write_behind
// (the stage's writer: the change is in memory at once, durable a little later, and undone if its
// write fails). Not thread-safe: used on the pipeline thread only.
#pragma once

#include "motion_database.hpp"
#include "style_synthesis.hpp"

#include <marionette/write_behind.hpp>

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace marionette::synthesizer {

struct mapping {
  std::string id;
  std::string mode = "gesture";     // "gesture" or "puppetry"
  std::string gesture;              // recognizer class name (gesture mode)
  std::string clip;                 // clip name (gesture mode)
  std::vector<std::string> joints;  // groups or bone names
  edit_operation operation = edit_operation::blend;
  double alpha = 0.5;
  int components = 1;
  bool speed = true;        // speed -> playback rate
  bool amplitude = true;    // amplitude -> gain of the gesture component
  bool duration = false;    // duration -> clip length (plays over the gesture's duration)
  std::string orientation;  // orientation -> offset of this bone ("" = none)
  double orientation_gain = 1.0;

  std::vector<int> bones;  // resolved joints
};

nlohmann::json to_json(const mapping& m);

// Validates a mapping body. Throws sdk::http_error: 400 for a wrong shape or type, 422 for a
// value that does not fit (unknown clip, joint or operation, alpha outside 0..1, bad names).
mapping parse_mapping(const nlohmann::json& body, const motion_database& clips);

class mapping_store {
 public:
  explicit mapping_store(std::string file = "");  // "" = not persisted
  void use_writer(sdk::write_behind& writer) { writer_ = &writer; }
  std::vector<std::string> load(const motion_database& clips);  // problems, one per skipped mapping
  // Fills a store that has no file yet from `seed_file` (same format) and persists it; a store
  // with a file keeps it, so edits and deletions survive. Throws std::invalid_argument naming the
  // seed file and the mapping on any problem: a seed is shipped configuration, not user data.
  void seed(const std::string& seed_file, const motion_database& clips);

  const std::map<std::string, mapping>& all() const { return mappings_; }
  const mapping* find(const std::string& id) const;
  const mapping* for_gesture(const std::string& gesture) const;  // first by id
  std::string next_id() const;
  // Insert or replace, then persist; remove. A write that fails puts the mappings back as they
  // are on disk (inline: before this throws sdk::storage_error).
  void put(mapping m);
  bool remove(const std::string& id);
  bool uses_clip(const std::string& clip) const;

 private:
  std::string file_text() const;
  // Queues the file's new text; `previous` is what the mappings go back to if it fails.
  void save(std::map<std::string, mapping> previous);
  std::string file_;
  sdk::write_behind* writer_ = &sdk::inline_writer();
  std::map<std::string, mapping> mappings_;
};

}  // namespace marionette::synthesizer
