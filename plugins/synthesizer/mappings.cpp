#include "mappings.hpp"

#include <marionette/atomic_file.hpp>
#include <marionette/json_limits.hpp>
#include <marionette/sdk.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace marionette::synthesizer {

nlohmann::json to_json(const mapping& m) {
  return {{"id", m.id},
          {"mode", m.mode},
          {"gesture", m.gesture},
          {"clip", m.clip},
          {"joints", m.joints},
          {"operation", operation_name(m.operation)},
          {"alpha", m.alpha},
          {"components", m.components},
          {"modulations",
           {{"speed", m.speed},
            {"amplitude", m.amplitude},
            {"duration", m.duration},
            {"orientation", m.orientation.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.orientation)},
            {"orientation_gain", m.orientation_gain}}}};
}

namespace {

using sdk::http_error;

nlohmann::json field(const nlohmann::json& o, const char* name, nlohmann::json::value_t type,
                     const nlohmann::json& fallback, const std::string& path) {
  if (!o.contains(name)) return fallback;
  const nlohmann::json& v = o.at(name);
  const bool number_ok = type == nlohmann::json::value_t::number_float && v.is_number();
  const bool int_ok = type == nlohmann::json::value_t::number_integer && v.is_number_integer();
  if (!(v.type() == type || number_ok || int_ok))
    throw http_error(400, "invalid mapping", path + name + ": wrong type");
  return v;
}

bool valid_label(const std::string& s) {
  static const std::regex pattern("^[A-Za-z0-9_.-]{1,64}$");
  return std::regex_match(s, pattern);
}

}  // namespace

mapping parse_mapping(const nlohmann::json& body, const motion_database& clips) {
  using vt = nlohmann::json::value_t;
  if (!body.is_object()) throw http_error(400, "invalid mapping", "the body must be a JSON object");
  static const std::vector<std::string> known{"id",        "mode",  "gesture",    "clip",       "joints",
                                              "operation", "alpha", "components", "modulations"};
  for (const auto& [key, value] : body.items())
    if (std::find(known.begin(), known.end(), key) == known.end())
      throw http_error(400, "invalid mapping", key + ": unknown field");
  mapping m;
  const nlohmann::json none;
  const nlohmann::json empty_string = "";
  m.id = field(body, "id", vt::string, empty_string, "").get<std::string>();
  m.mode = field(body, "mode", vt::string, nlohmann::json("gesture"), "").get<std::string>();
  m.gesture = field(body, "gesture", vt::string, empty_string, "").get<std::string>();
  m.clip = field(body, "clip", vt::string, empty_string, "").get<std::string>();
  const nlohmann::json joints = field(body, "joints", vt::array, none, "");
  if (joints.is_null()) throw http_error(400, "invalid mapping", "joints: required");
  for (const auto& j : joints) {
    if (!j.is_string()) throw http_error(400, "invalid mapping", "joints: must be strings");
    m.joints.push_back(j.get<std::string>());
  }
  const std::string op = field(body, "operation", vt::string, nlohmann::json("blend"), "").get<std::string>();
  m.alpha = field(body, "alpha", vt::number_float, nlohmann::json(0.5), "").get<double>();
  m.components = field(body, "components", vt::number_integer, nlohmann::json(1), "").get<int>();
  const nlohmann::json mod = field(body, "modulations", vt::object, nlohmann::json::object(), "");
  for (const auto& [key, value] : mod.items())
    if (key != "speed" && key != "amplitude" && key != "duration" && key != "orientation" &&
        key != "orientation_gain")
      throw http_error(400, "invalid mapping", "modulations." + key + ": unknown field");
  m.speed = field(mod, "speed", vt::boolean, nlohmann::json(true), "modulations.").get<bool>();
  m.amplitude = field(mod, "amplitude", vt::boolean, nlohmann::json(true), "modulations.").get<bool>();
  m.duration = field(mod, "duration", vt::boolean, nlohmann::json(false), "modulations.").get<bool>();
  if (mod.contains("orientation") && !mod.at("orientation").is_null())
    m.orientation = field(mod, "orientation", vt::string, empty_string, "modulations.").get<std::string>();
  m.orientation_gain =
      field(mod, "orientation_gain", vt::number_float, nlohmann::json(1.0), "modulations.").get<double>();

  // Values (422).
  auto unprocessable = [](const std::string& detail) { return http_error(422, "invalid mapping", detail); };
  if (!m.id.empty() && !valid_label(m.id))
    throw unprocessable("id: letters, digits, '.', '_' and '-', 1 to 64");
  if (m.mode != "gesture" && m.mode != "puppetry")
    throw unprocessable("mode: must be 'gesture' or 'puppetry'");
  if (!parse_operation(op, m.operation))
    throw unprocessable("operation: must be blend, add, tune or transfer");
  if (!(m.alpha >= 0.0 && m.alpha <= 1.0)) throw unprocessable("alpha: must be within 0..1");
  if (m.components < 1 || m.components > 64) throw unprocessable("components: must be within 1..64");
  if (!(m.orientation_gain >= -10.0 && m.orientation_gain <= 10.0))
    throw unprocessable("modulations.orientation_gain: must be within -10..10");
  if (m.joints.empty()) throw unprocessable("joints: at least one group or bone");
  std::string unknown;
  const auto bones = resolve_joints(m.joints, &unknown);
  if (!bones) throw unprocessable("joints: unknown group or bone '" + unknown + "'");
  m.bones = *bones;
  if (!m.orientation.empty() && !bone_by_name(m.orientation))
    throw unprocessable("modulations.orientation: unknown bone '" + m.orientation + "'");
  if (m.mode == "gesture") {
    if (!valid_label(m.gesture))
      throw unprocessable("gesture: a class name of letters, digits, '.', '_' and '-'");
    if (m.clip.empty()) throw unprocessable("clip: required in gesture mode");
    if (!clips.find(m.clip)) throw unprocessable("clip: no clip named '" + m.clip + "'");
  } else {
    if (!m.gesture.empty() && !valid_label(m.gesture)) throw unprocessable("gesture: bad class name");
    if (!m.clip.empty() && !clips.find(m.clip)) throw unprocessable("clip: no clip named '" + m.clip + "'");
  }
  return m;
}

mapping_store::mapping_store(std::string file) : file_(std::move(file)) {}

std::vector<std::string> mapping_store::load(const motion_database& clips) {
  std::vector<std::string> problems;
  if (file_.empty() || !std::filesystem::exists(file_)) return problems;
  std::ifstream in(file_);
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json doc = sdk::parse_json_or_discarded(text.str());
  if (!doc.is_object() || !doc.contains("mappings") || !doc["mappings"].is_array()) {
    problems.push_back(file_ + ": not a mappings file");
    return problems;
  }
  for (const auto& item : doc["mappings"]) {
    try {
      mapping m = parse_mapping(item, clips);
      mappings_[m.id] = std::move(m);
    } catch (const sdk::http_error& e) {
      problems.push_back(item.value("id", std::string("?")) + ": " + e.detail().dump());
    }
  }
  return problems;
}

void mapping_store::seed(const std::string& seed_file, const motion_database& clips) {
  if (!file_.empty() && std::filesystem::exists(file_)) return;
  std::ifstream in(seed_file);
  if (!in) throw std::invalid_argument(seed_file + ": no such file");
  std::ostringstream text;
  text << in.rdbuf();
  const nlohmann::json doc = sdk::parse_json_or_discarded(text.str());
  if (!doc.is_object() || !doc.contains("mappings") || !doc["mappings"].is_array())
    throw std::invalid_argument(seed_file + ": not a mappings file ({\"mappings\": [...]})");
  std::map<std::string, mapping> seeded;
  for (std::size_t i = 0; i < doc["mappings"].size(); ++i) {
    try {
      mapping m = parse_mapping(doc["mappings"][i], clips);
      seeded[m.id] = std::move(m);
    } catch (const sdk::http_error& e) {
      throw std::invalid_argument(seed_file + ": mappings[" + std::to_string(i) + "]: " + e.detail().dump());
    }
  }
  mappings_ = std::move(seeded);
  if (!file_.empty())
    sdk::write_file_atomically(file_, file_text());  // at creation, not on the pipeline thread
}

const mapping* mapping_store::find(const std::string& id) const {
  auto it = mappings_.find(id);
  return it == mappings_.end() ? nullptr : &it->second;
}

const mapping* mapping_store::for_gesture(const std::string& gesture) const {
  for (const auto& [id, m] : mappings_)
    if (m.mode == "gesture" && m.gesture == gesture) return &m;
  return nullptr;
}

std::string mapping_store::next_id() const {
  for (int i = 1;; ++i) {
    std::string id = "m";  // appended, not "m" + ...: gcc 12 warns falsely (-Wrestrict) on that
    id += std::to_string(i);
    if (!mappings_.count(id)) return id;
  }
}

void mapping_store::put(mapping m) {
  auto previous = mappings_;
  mappings_[m.id] = std::move(m);
  save(std::move(previous));
}

bool mapping_store::remove(const std::string& id) {
  auto previous = mappings_;
  if (!mappings_.erase(id)) return false;
  save(std::move(previous));
  return true;
}

bool mapping_store::uses_clip(const std::string& clip) const {
  for (const auto& [id, m] : mappings_)
    if (m.clip == clip) return true;
  return false;
}

std::string mapping_store::file_text() const {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& [id, m] : mappings_) list.push_back(to_json(m));
  return nlohmann::json{{"mappings", list}}.dump(2) + "\n";
}

void mapping_store::save(std::map<std::string, mapping> previous) {
  if (file_.empty()) return;
  auto kept = std::make_shared<std::map<std::string, mapping>>(std::move(previous));
  writer_->write(file_, file_text(), [this, kept] { mappings_ = std::move(*kept); });
}

}  // namespace marionette::synthesizer
