// The motion database: named clips, each kept as its BVH text and retargeted once onto the avatar
// skeleton. Clips come from a folder (read-only, e.g. the bundled data/clips) and from uploads,
// which are persisted atomically as <data_dir>/clips/<name>.bvh. Not thread-safe: the stage uses
// it on the pipeline thread only.
#pragma once

#include "joint_limits.hpp"
#include "retarget.hpp"

#include <marionette/write_behind.hpp>

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace marionette::synthesizer {

struct clip_entry {
  std::string name;
  std::string origin;  // "folder" or "uploaded"
  std::string profile;
  int source_joints = 0;
  avatar_clip clip;
};

class motion_database {
 public:
  // upload_dir: where uploads are persisted ("" = not persisted).
  explicit motion_database(std::string upload_dir = "");
  // Uploads are written (and removed) through `writer` (the stage's): a failure puts the clips
  // back as they are on disk (inline: before add or remove throws sdk::storage_error).
  void use_writer(sdk::write_behind& writer) { writer_ = &writer; }

  // Loads every *.bvh of dir and its sub-folders (by path order); returns "file: reason" for each
  // one skipped (a later file of the same name replaces an earlier one).
  std::vector<std::string> load_folder(const std::string& dir, const std::string& origin);
  // Loads the persisted uploads.
  std::vector<std::string> load_uploads();

  // Parses, retargets and stores a clip; persists it when origin is "uploaded".
  // Throws bvh_error / std::invalid_argument for a bad clip; replaces a clip of the same name.
  const clip_entry& add(const std::string& name, const std::string& bvh_text, const std::string& origin);
  bool remove(const std::string& name);  // also removes its persisted file
  const clip_entry* find(const std::string& name) const;
  const std::map<std::string, clip_entry>& clips() const { return clips_; }

  // Joint limits from every clip (recomputed after a change).
  const joint_limits& limits() const;

  static bool valid_name(const std::string& name);
  static nlohmann::json describe(const clip_entry& e);

 private:
  // The clip `name` back as `previous` had it (nullopt: absent), after a write that failed.
  void put_back(const std::string& name, const std::optional<clip_entry>& previous);
  std::string upload_dir_;
  sdk::write_behind* writer_ = &sdk::inline_writer();
  std::map<std::string, clip_entry> clips_;
  mutable std::optional<joint_limits> limits_;
};

}  // namespace marionette::synthesizer
