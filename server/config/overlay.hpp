// The pipeline edits made at runtime (PUT /api/pipeline/stages/{id}), kept in the data dir as
// overlay.json over the config file: at start-up each edited stage takes its stage type and params
// from the overlay instead of the file. Deleting an entry returns the stage to the file.
//
// File: {"format": "marionette.overlay/1", "pipelines": {"<pipeline>": {"<stage id>":
//        {"stage": "sensor.tcp", "params": {...}, "changed": "2026-12-22T10:00:00Z"}}}}
// A plain value type; the daemon serialises its writes.
#pragma once

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "config/config.hpp"

namespace marionette::config {

struct stage_edit {
  std::string stage;      // the stage type
  nlohmann::json params;  // as the client gave them (relative paths are the config folder's)
  std::string changed;    // UTC, ISO 8601
};

struct overlay {
  std::map<std::string, std::map<std::string, stage_edit>> pipelines;  // pipeline -> stage id -> edit

  const stage_edit* find(const std::string& pipeline, const std::string& id) const;
  bool empty() const;
  nlohmann::json to_json() const;
};

// Where the daemon keeps it.
std::filesystem::path overlay_file(const daemon_config& cfg);

// Reads the overlay (an empty one when the file does not exist). Throws config_error naming the
// file and the field for bad JSON or a bad entry.
overlay load_overlay(const std::filesystem::path& file);

// Writes it atomically (the old file stays whole on failure); throws sdk::storage_error.
void save_overlay(const std::filesystem::path& file, const overlay& o);

// Puts the overlay's stage types and params into the config's pipelines, and marks each edited
// stage (stage_config::edited_in = `file`). Returns the entries that name a pipeline or stage the file no
// longer has, as "pipeline/id" (they are kept in the overlay, and not applied).
std::vector<std::string> apply_overlay(const overlay& o, const std::filesystem::path& file,
                                       daemon_config& cfg);

// Now, as the overlay's "changed" stamps write it.
std::string utc_now();

}  // namespace marionette::config
