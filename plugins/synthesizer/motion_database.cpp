#include "motion_database.hpp"

#include <marionette/atomic_file.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace marionette::synthesizer {

namespace fs = std::filesystem;

motion_database::motion_database(std::string upload_dir) : upload_dir_(std::move(upload_dir)) {}

bool motion_database::valid_name(const std::string& name) {
  static const std::regex pattern("^[A-Za-z0-9_-]{1,64}$");
  return std::regex_match(name, pattern);
}

std::vector<std::string> motion_database::load_folder(const std::string& dir, const std::string& origin) {
  std::vector<std::string> problems;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return problems;
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (it.depth() > 2) it.disable_recursion_pending();
    if (it->is_regular_file() && it->path().extension() == ".bvh") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  for (const fs::path& p : files) {
    const std::string name = p.stem().string();
    try {
      if (!valid_name(name))
        throw std::invalid_argument("bad clip name (letters, digits, _ and -, at most 64)");
      std::ifstream in(p, std::ios::binary);
      std::ostringstream text;
      text << in.rdbuf();
      auto entry = clip_entry{name, origin, "", 0, {}};
      const bvh_motion m = parse_bvh(text.str());
      retarget_result r = retarget(m, name);
      entry.profile = r.profile;
      entry.source_joints = static_cast<int>(m.joints.size());
      entry.clip = std::move(r.clip);
      clips_[name] = std::move(entry);
      limits_.reset();
    } catch (const std::exception& e) {
      problems.push_back(p.filename().string() + ": " + e.what());
    }
  }
  return problems;
}

std::vector<std::string> motion_database::load_uploads() {
  return upload_dir_.empty() ? std::vector<std::string>{} : load_folder(upload_dir_, "uploaded");
}

const clip_entry& motion_database::add(const std::string& name, const std::string& text,
                                       const std::string& origin) {
  if (!valid_name(name)) throw std::invalid_argument("bad clip name (letters, digits, _ and -, at most 64)");
  const bvh_motion m = parse_bvh(text);
  retarget_result r = retarget(m, name);
  clip_entry e{name, origin, r.profile, static_cast<int>(m.joints.size()), std::move(r.clip)};
  std::optional<clip_entry> previous;
  if (auto it = clips_.find(name); it != clips_.end()) previous = std::move(it->second);
  clips_[name] = std::move(e);
  limits_.reset();
  if (origin == "uploaded" && !upload_dir_.empty())
    writer_->write(fs::path(upload_dir_) / (name + ".bvh"), text,
                   [this, name, kept = std::make_shared<std::optional<clip_entry>>(std::move(previous))] {
                     put_back(name, *kept);
                   });
  return clips_.at(name);
}

bool motion_database::remove(const std::string& name) {
  auto it = clips_.find(name);
  if (it == clips_.end()) return false;
  auto kept = std::make_shared<std::optional<clip_entry>>(std::move(it->second));
  clips_.erase(it);
  limits_.reset();
  if ((*kept)->origin == "uploaded" && !upload_dir_.empty())
    writer_->remove(fs::path(upload_dir_) / (name + ".bvh"), [this, name, kept] { put_back(name, *kept); });
  return true;
}

void motion_database::put_back(const std::string& name, const std::optional<clip_entry>& previous) {
  if (previous)
    clips_[name] = *previous;
  else
    clips_.erase(name);
  limits_.reset();
}

const clip_entry* motion_database::find(const std::string& name) const {
  auto it = clips_.find(name);
  return it == clips_.end() ? nullptr : &it->second;
}

const joint_limits& motion_database::limits() const {
  if (!limits_) {
    std::vector<const avatar_clip*> all;
    for (const auto& [name, e] : clips_) all.push_back(&e.clip);
    limits_ = limits_from_clips(all);
  }
  return *limits_;
}

nlohmann::json motion_database::describe(const clip_entry& e) {
  return {{"name", e.name},
          {"origin", e.origin},
          {"profile", e.profile},
          {"source_joints", e.source_joints},
          {"frames", e.clip.frames.size()},
          {"frame_time", e.clip.frame_time},
          {"duration", e.clip.duration()}};
}

}  // namespace marionette::synthesizer
