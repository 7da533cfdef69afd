#include "recognizer_stage.hpp"

#include "recording_preparation.hpp"

#include <marionette/atomic_file.hpp>

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

namespace marionette::recognizer {

namespace {

// Feature dimensions the stage's frames give (every group of a mar_motion_sample is known).
std::size_t motion_dims(const feature_settings& f) {
  motion_frame sample;
  sample.accel = sample.gyro = sample.mag = sample.linear_accel = sample.euler = vec3{0, 0, 0};
  std::size_t dims = 0;
  for (const auto& c : available_channels(f, sample)) dims += channel_width(c.name, sample);
  return dims;
}

// The sample field a feature channel is computed from.
std::string frame_field_of(const std::string& channel) {
  if (channel == "linear_accel_local") return "linear_accel";
  if (channel == "rotation" || channel == "tilt") return "euler";
  return channel;
}

// The largest magnitude of a motion sample's vector component from REST (rad/s, m/s^2, rad, uT):
// a hundred times what sensors measure, and small enough that the features computed from it
// (squares, sums over thousands of samples) stay finite.
constexpr double max_sample_component = 1e4;
constexpr double max_sample_time = 1e9;  // s

vec3 vec3_field(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) return nan3;
  const auto& v = j.at(key);
  const auto component = [](const nlohmann::json& x) {
    return x.is_number() && std::fabs(x.get<double>()) <= max_sample_component;
  };
  if (!v.is_array() || v.size() != 3 || !component(v[0]) || !component(v[1]) || !component(v[2]))
    throw sdk::http_error(422, "invalid example",
                          path + "." + key + ": must be an array of 3 numbers from -1e4 to 1e4");
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

gesture_class* find_in(std::vector<gesture_class>& classes, const std::string& name) {
  for (auto& c : classes)
    if (c.name == name) return &c;
  return nullptr;
}

std::size_t own_examples(const gesture_class& c) {
  return static_cast<std::size_t>(std::count_if(c.examples.begin(), c.examples.end(),
                                                [](const gesture_example& e) { return !e.adapted; }));
}

// The size of a JSON array field, 0 when it is absent or not an array (the parsers say why).
std::size_t array_size(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j.at(key).is_array() ? j.at(key).size() : 0;
}

std::string utc_stamp() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%dT%H%M%SZ", &tm);
  return text;
}

}  // namespace

recognizer_stage::recognizer_stage(sdk::host_ref host, const nlohmann::json& params) : stage(host) {
  for (const char* name : {"recognized", "rejected", "partial", "recordings_abandoned"}) host.declare(name);
  try {
    settings_ = parse_settings(params);
  } catch (const std::invalid_argument& e) {
    throw sdk::bad_params(e.what());
  }
  settings_.classifier.dtw = settings_.dtw;
  dims_ = motion_dims(settings_.features);
  if (dims_ == 0)
    throw sdk::bad_params("features.channels: no channel a motion sample carries (\"extra\" is for files)");
  const std::string dir = host.data_dir();
  if (!dir.empty()) file_ = template_file(std::filesystem::path(dir) / settings_.store_file, dims_);
  const auto& store_path = file_.path();
  // The seed is read only while there is no store: afterwards the user's edits (deletions too) win.
  const bool seed =
      !settings_.initial_templates.empty() && (store_path.empty() || !std::filesystem::exists(store_path));
  if (seed) {
    if (!std::filesystem::is_regular_file(settings_.initial_templates))
      throw sdk::bad_params("initial_templates: " + settings_.initial_templates + ": no such file");
    try {
      classes_ = load_store(settings_.initial_templates, dims_);  // its errors name the file
    } catch (const std::exception& e) {
      throw sdk::bad_params(std::string("initial_templates: ") + e.what());
    }
  } else if (!store_path.empty()) {
    store_contents stored = read_store(store_path, dims_);
    classes_ = std::move(stored.classes);
    unreadable_ = std::move(stored.unreadable);
  }
  // A store with entries that do not read (edited by hand, written by another version) starts
  // with the others; the file as it was is kept beside it before it is rewritten without them.
  const bool rewrite = !unreadable_.empty();
  if (rewrite) keep_unreadable_store();
  // Recent recognitions beyond what the settings keep go (all of them when adaptation is off).
  bool trimmed = false;
  for (auto& c : classes_) trimmed = keep_latest_adapted(c, settings_.training.recent_examples) || trimmed;
  if (trimmed) host.info("dropped recent recognitions beyond training.recent_examples");
  for (auto& c : classes_) train_class(c, settings_.training, settings_.dtw);
  for (const auto& c : classes_) next_example_ += c.examples.size();
  if (seed || trimmed || rewrite)
    save();
  else if (!store_path.empty())
    file_.text(classes_);  // the examples' text is made now, at start, not at the first edit
  live_ = std::make_unique<live_recognizer>(settings_, &classes_);
  state_ext_.describe = &recognizer_stage::describe_state;
  add_routes();
}

const void* recognizer_stage::extension(std::string_view id) const {
  if (id == MARIONETTE_EXT_STATE) return &state_ext_;
  return nullptr;
}

size_t recognizer_stage::describe_state(const mar_stage* stage, char* buffer, size_t size) {
  const auto* self =
      static_cast<const recognizer_stage*>(static_cast<sdk::detail::stage_box*>(stage->impl)->object.get());
  std::size_t examples = 0;
  for (const auto& c : self->classes_) examples += c.examples.size();
  const std::string text = nlohmann::json{
      {"file", self->file_.path().string()},
      {"classes", self->classes_.size()},
      {"examples", examples},
      {"unreadable",
       self->unreadable_}}.dump();
  if (size > 0) {
    const std::size_t n = std::min(size - 1, text.size());
    std::memcpy(buffer, text.data(), n);
    buffer[n] = '\0';
  }
  return text.size();
}

void recognizer_stage::save() { file_.save(classes_); }

void recognizer_stage::keep_unreadable_store() {
  const auto& path = file_.path();
  for (const auto& problem : unreadable_)
    host().error(fmt::format("{}: left out: {}", path.string(), problem));
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  std::filesystem::path copy = path;
  copy += ".unreadable-" + utc_stamp();
  sdk::write_file_atomically(copy, text.str());  // throws: the stage does not start over a full disk
  host().warn(fmt::format("the store as it was is kept in {}", copy.string()));
}

void recognizer_stage::commit(std::vector<gesture_class> next) {
  // The whole file is made here, on the pipeline thread; the writer thread only writes it.
  std::string text;
  if (!file_.path().empty()) {
    try {
      text = file_.text(next);
    } catch (...) {
      file_.forget_all();  // the kept texts may be next's; the next save writes them all afresh
      throw;
    }
  }
  auto previous = std::make_shared<std::vector<gesture_class>>(std::exchange(classes_, std::move(next)));
  classes_changed();
  if (file_.path().empty()) return;
  // A write that fails puts the classes back as they are on disk (on the pipeline thread; inline,
  // before write() throws), and the request that made the change is answered 500.
  writer().write(file_.path(), std::move(text), [this, previous] {
    classes_ = std::move(*previous);
    file_.forget_all();  // the kept texts may be of the reverted classes
    classes_changed();
    host().warn(fmt::format("{}: an edit was not saved and is undone", file_.path().string()));
  });
}

void recognizer_stage::commit_class(gesture_class updated) {
  gesture_class* current = find_in(classes_, updated.name);
  if (!current) throw std::logic_error("commit_class: no class " + updated.name);
  auto previous = std::make_shared<gesture_class>(std::exchange(*current, std::move(updated)));
  auto put_back = [this, previous] {
    if (gesture_class* c = find_in(classes_, previous->name)) *c = std::move(*previous);
    file_.forget_all();  // the kept texts may be of the class put back
    classes_changed();
  };
  std::string text;
  if (!file_.path().empty()) {
    try {
      text = file_.text(classes_);
    } catch (...) {
      put_back();
      throw;
    }
  }
  classes_changed();
  if (file_.path().empty()) return;
  writer().write(file_.path(), std::move(text), [this, put_back] {
    put_back();
    host().warn(fmt::format("{}: an edit was not saved and is undone", file_.path().string()));
  });
}

void recognizer_stage::classes_changed() {
  live_->classes_changed();
  host().gauge("templates", static_cast<double>(classes_.size()));
}

gesture_class& recognizer_stage::find_class(const std::string& name) {
  if (gesture_class* c = find_in(classes_, name)) return *c;
  throw sdk::http_error(404, "unknown template", name);
}

void recognizer_stage::check_room(const std::vector<gesture_class>& classes, const std::string& name,
                                  std::size_t adding) const {
  const auto& l = settings_.limits;
  const auto it =
      std::find_if(classes.begin(), classes.end(), [&](const gesture_class& c) { return c.name == name; });
  if (it == classes.end() && classes.size() >= l.classes)
    throw sdk::http_error(
        422, "too many classes",
        fmt::format("the recognizer holds {} classes, the limit (limits.classes)", l.classes));
  const std::size_t has = it == classes.end() ? 0 : own_examples(*it);
  if (has + adding > l.examples_per_class)
    throw sdk::http_error(422, "too many examples",
                          fmt::format("{}: {} examples, over the limit of {} (limits.examples_per_class)",
                                      name, has + adding, l.examples_per_class));
}

void recognizer_stage::check_length(std::size_t samples, const std::string& path) const {
  if (samples > settings_.limits.samples_per_example)
    throw sdk::http_error(422, "example too long",
                          fmt::format("{}: {} samples, over the limit of {} (limits.samples_per_example)",
                                      path, samples, settings_.limits.samples_per_example));
}

void recognizer_stage::check_request(std::size_t examples) const {
  if (examples > settings_.limits.examples_per_request)
    throw sdk::http_error(422, "import too large",
                          fmt::format("{} examples in one request, over the limit of {} "
                                      "(limits.examples_per_request)",
                                      examples, settings_.limits.examples_per_request));
}

void recognizer_stage::add_example(const std::string& name, gesture_example e) {
  check_room(classes_, name, 1);
  std::vector<gesture_class> next = classes_;
  gesture_class* c = find_in(next, name);
  if (!c) {
    next.emplace_back().name = name;
    c = &next.back();
  }
  if (e.id.empty()) e.id = fresh_example_id(*c, 'e');
  add_to(*c, e);
  commit(std::move(next));
}

void recognizer_stage::add_to(gesture_class& c, gesture_example& e) const {
  for (const auto& other : c.examples)
    if (other.id == e.id) throw sdk::http_error(409, "example exists", e.id);
  c.examples.push_back(e);
  train_class(c, settings_.training, settings_.dtw);  // only this class is retrained
}

std::function<sdk::http_response()> recognizer_stage::prepare_import(const nlohmann::json& body) {
  // [worker thread]: only what never changes (dims, settings) is read here.
  const bool replace =
      body.contains("replace") && body.at("replace").is_boolean() && body.at("replace").get<bool>();
  std::size_t listed = 0;
  // The counts first: a request over a limit costs nothing more.
  if (body.at("classes").is_array()) {
    const auto& list = body.at("classes");
    listed = list.size();
    std::size_t examples = 0;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::size_t n = array_size(list[i], "examples");
      examples += n;
      if (n > settings_.limits.examples_per_class)
        throw sdk::http_error(422, "too many examples",
                              fmt::format("classes[{}]: {} examples, over the limit of {} "
                                          "(limits.examples_per_class)",
                                          i, n, settings_.limits.examples_per_class));
      if (list[i].is_object() && list[i].contains("examples") && list[i].at("examples").is_array())
        for (std::size_t k = 0; k < n; ++k)
          check_length(array_size(list[i].at("examples")[k], "features"),
                       fmt::format("classes[{}].examples[{}].features", i, k));
    }
    check_request(examples);
  }
  auto incoming = std::make_shared<std::vector<gesture_class>>();
  try {
    *incoming = store_from_json(body, dims_);
  } catch (const std::invalid_argument& e) {
    throw sdk::http_error(422, "invalid template set", e.what());
  }
  // Trained, and the stored text of each example made, before the pipeline thread sees them.
  auto texts = std::make_shared<std::vector<std::map<std::string, std::string>>>();
  for (auto& c : *incoming) {
    train_class(c, settings_.training, settings_.dtw);
    texts->push_back(example_texts(c));
  }
  return [this, replace, listed, incoming, texts] {
    // [pipeline thread]: what depends on the classes held now.
    if ((replace ? 0 : classes_.size()) + listed > settings_.limits.classes)
      throw sdk::http_error(422, "too many classes",
                            fmt::format("{} classes after the import, over the limit of {} (limits.classes)",
                                        (replace ? 0 : classes_.size()) + listed, settings_.limits.classes));
    if (!replace)
      for (const auto& c : *incoming)
        if (find_in(classes_, c.name)) throw sdk::http_error(409, "template exists", c.name);
    std::vector<gesture_class> next = replace ? std::vector<gesture_class>{} : classes_;
    if (replace) file_.forget_all();
    const std::size_t imported = incoming->size();
    std::size_t imported_examples = 0;
    for (std::size_t i = 0; i < incoming->size(); ++i) {
      gesture_class& c = (*incoming)[i];
      file_.prime(c.name, std::move((*texts)[i]));
      imported_examples += c.examples.size();
      next.push_back(std::move(c));
    }
    commit(std::move(next));
    next_example_ += imported_examples;
    return sdk::http_response::json({{"imported", imported}, {"classes", classes_.size()}}, 201);
  };
}

sdk::http_response recognizer_stage::add_class(const nlohmann::json& body) {
  if (!body.contains("name") || !body.at("name").is_string())
    throw sdk::http_error(422, "invalid template", "name: is required (a string)");
  const std::string name = body.at("name").get<std::string>();
  if (!valid_class_name(name))
    throw sdk::http_error(422, "invalid template", "name: must be 1 to 64 characters of A-Z a-z 0-9 . _ -");
  if (find_in(classes_, name)) throw sdk::http_error(409, "template exists", name);
  if (!body.contains("examples") || !body.at("examples").is_array() || body.at("examples").empty())
    throw sdk::http_error(422, "invalid template", "examples: must be a non-empty array");
  const auto& ex = body.at("examples");
  check_request(ex.size());
  check_room(classes_, name, ex.size());
  gesture_class c;
  c.name = name;
  for (std::size_t i = 0; i < ex.size(); ++i) {
    gesture_example e = example_from_body(ex[i], "examples[" + std::to_string(i) + "]", i);
    if (e.id.empty()) e.id = fresh_example_id(c, 'e');
    c.examples.push_back(std::move(e));
  }
  if (body.contains("threshold") && !body.at("threshold").is_null()) {
    const auto& t = body.at("threshold");
    if (!t.is_number() || !(t.get<double>() >= 0 && t.get<double>() <= max_stored_magnitude))
      throw sdk::http_error(422, "invalid template", "threshold: must be a number from 0 to 1e6");
    c.threshold = t.get<double>();
    c.threshold_fixed = true;
  }
  train_class(c, settings_.training, settings_.dtw);
  file_.forget(c.name);
  std::vector<gesture_class> next = classes_;
  next.push_back(std::move(c));
  commit(std::move(next));
  return sdk::http_response::json(class_to_json(classes_.back(), false), 201);
}

gesture_example recognizer_stage::example_from_body(const nlohmann::json& body, const std::string& path,
                                                    std::size_t index) const {
  if (!body.is_object()) throw sdk::http_error(422, "invalid example", path + ": must be an object");
  if (body.contains("features")) {
    check_length(array_size(body, "features"), path + ".features");
    try {
      return example_from_json(body, path, dims_);
    } catch (const std::invalid_argument& e) {
      throw sdk::http_error(422, "invalid example", e.what());
    }
  }
  if (!body.contains("samples") || !body.at("samples").is_array())
    throw sdk::http_error(422, "invalid example",
                          path + ": needs \"samples\" (motion samples) or \"features\"");
  const auto& samples = body.at("samples");
  if (samples.size() < 3)
    throw sdk::http_error(422, "invalid example", path + ".samples: needs at least 3 samples");
  check_length(samples.size(), path + ".samples");
  std::vector<motion_frame> frames;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    const std::string sp = path + ".samples[" + std::to_string(i) + "]";
    if (!s.is_object() || !s.contains("t") || !s.at("t").is_number() ||
        !(std::fabs(s.at("t").get<double>()) <= max_sample_time))
      throw sdk::http_error(422, "invalid example", sp + ": needs a number \"t\" from -1e9 to 1e9 (seconds)");
    motion_frame f;
    f.t = s.at("t").get<double>();
    if (!frames.empty() && f.t < frames.back().t)
      throw sdk::http_error(422, "invalid example", sp + ".t: goes backwards");
    f.linear_accel = vec3_field(s, "linear_accel", sp);
    f.linear_accel_body = vec3_field(s, "linear_accel_body", sp);
    f.gyro = vec3_field(s, "gyro", sp);
    f.euler = vec3_field(s, "euler", sp);
    f.accel = vec3_field(s, "accel", sp);
    f.mag = vec3_field(s, "mag", sp);
    for (const auto& c : settings_.features.channels)
      if (c.name != "extra" && channel_width(c.name, f) == 0)
        throw sdk::http_error(422, "invalid example", sp + ": missing \"" + frame_field_of(c.name) + "\"");
    frames.push_back(f);
  }
  gesture_example e;
  if (body.contains("id") && body.at("id").is_string()) e.id = body.at("id").get<std::string>();
  // A recorded example keeps only its gesture (the rest around it is cut as the live stream's is).
  e.sample = recorded_gesture(frames, settings_);
  (void)index;
  return e;
}

void recognizer_stage::add_routes() {
  // GET /api/templates: summaries; ?export=1: the whole set with data (for import elsewhere).
  rest().add("GET", "/api/templates", false, [this](const sdk::http_request& r) {
    if (r.target.find("export=1") != std::string_view::npos ||
        r.target.find("export=true") != std::string_view::npos)
      return sdk::http_response{200, "application/json", file_.text(classes_)};
    nlohmann::json list = nlohmann::json::array();
    for (const auto& c : classes_) list.push_back(class_to_json(c, false));
    return sdk::http_response::json({{"templates", list},
                                     {"dims", dims_},
                                     {"limits", limits_to_json(settings_.limits)},
                                     {"unreadable", unreadable_}});
  });
  // POST /api/templates: one class {"name", "examples", "threshold"?}, or an import
  // {"classes": [...], "replace": bool} of an exported set.
  rest().add_prepared("POST", "/api/templates", true, [this](const sdk::http_request& r) {
    // Read on the stage's worker thread, and an import trained there too: the pipeline thread
    // only merges what was made.
    nlohmann::json body = r.json_object();
    if (body.contains("classes")) return prepare_import(body);
    return std::function<sdk::http_response()>([this, body = std::move(body)] { return add_class(body); });
  });
  rest().add("GET", "/api/templates/{name}", false, [this](const sdk::http_request& r) {
    return sdk::http_response::json(class_to_json(find_class(std::string(r.param("name"))), true));
  });
  // PUT /api/templates/{name}: replaces the examples and/or sets the threshold (null: learned).
  rest().add("PUT", "/api/templates/{name}", true, [this](const sdk::http_request& r) {
    const std::string name(r.param("name"));
    gesture_class updated = find_class(name);
    const nlohmann::json body = r.json_object();
    if (body.contains("name") && body.at("name") != name)
      throw sdk::http_error(422, "invalid template", "name: does not match the URL");
    if (body.contains("examples")) {
      if (!body.at("examples").is_array() || body.at("examples").empty())
        throw sdk::http_error(422, "invalid template", "examples: must be a non-empty array");
      const auto& ex = body.at("examples");
      check_request(ex.size());
      if (ex.size() > settings_.limits.examples_per_class)
        throw sdk::http_error(422, "too many examples",
                              fmt::format("{}: {} examples, over the limit of {} (limits.examples_per_class)",
                                          name, ex.size(), settings_.limits.examples_per_class));
      updated.examples.clear();
      // The new examples may reuse the old ids: what was kept for those ids is dropped.
      updated.distances = {};
      for (std::size_t i = 0; i < ex.size(); ++i) {
        gesture_example e = example_from_body(ex[i], "examples[" + std::to_string(i) + "]", i);
        if (e.id.empty()) e.id = fresh_example_id(updated, 'e');
        updated.examples.push_back(std::move(e));
      }
      file_.forget(name);
    }
    if (body.contains("threshold")) {
      const auto& t = body.at("threshold");
      if (t.is_null()) {
        updated.threshold_fixed = false;
      } else if (t.is_number() && t.get<double>() >= 0 && t.get<double>() <= max_stored_magnitude) {
        updated.threshold = t.get<double>();
        updated.threshold_fixed = true;
      } else {
        throw sdk::http_error(422, "invalid template", "threshold: must be a number from 0 to 1e6, or null");
      }
    }
    train_class(updated, settings_.training, settings_.dtw);
    std::vector<gesture_class> next = classes_;
    *find_in(next, name) = std::move(updated);
    commit(std::move(next));
    return sdk::http_response::json(class_to_json(find_class(name), false));
  });
  rest().add("DELETE", "/api/templates/{name}", true, [this](const sdk::http_request& r) {
    const std::string name(r.param("name"));
    find_class(name);
    std::vector<gesture_class> next = classes_;
    std::erase_if(next, [&](const gesture_class& c) { return c.name == name; });
    commit(std::move(next));
    file_.forget(name);  // also without a file to save, where nothing else would drop its text
    return sdk::http_response::json({{"deleted", name}});
  });
  // POST /api/templates/{name}/examples: the class is retrained on the worker thread from a copy
  // taken now, and the result applied only if the class has not changed since (else it is
  // retrained again there): samples never wait for the DTW comparisons of an edit.
  rest().add_staged("POST", "/api/templates/{name}/examples", true, [this](const sdk::http_request& r) {
    const std::string name(r.param("name"));
    const gesture_class& target = find_class(name);
    check_room(classes_, name, 1);
    auto copy = std::make_shared<gesture_class>(target);
    // The id an example without one gets, chosen here where ids are counted.
    std::string id = fresh_example_id(*copy, 'e');
    return sdk::rest_service::computed_step([this, name, copy, id, body = std::string(r.body)] {
      // [worker thread] only settings_ and dims_, which never change, are read here.
      sdk::http_request view;
      view.body = body;
      gesture_example e = example_from_body(view.json_object(), "example", 0);
      if (e.id.empty()) e.id = id;
      const std::uint64_t revision = copy->revision;
      add_to(*copy, e);
      return std::function<sdk::http_response()>([this, name, copy, revision, e = std::move(e)]() mutable {
        gesture_class* current = find_in(classes_, name);
        if (!current) throw sdk::http_error(404, "unknown template", name);
        if (current->revision == revision) {
          commit_class(std::move(*copy));
        } else {
          add_example(name, std::move(e));  // changed since the copy: retrained here
        }
        return sdk::http_response::json(class_to_json(find_class(name), false), 201);
      });
    });
  });
  // POST /api/recordings {"template": name, "mode": "next" | "manual"}.
  rest().add("POST", "/api/recordings", true, [this](const sdk::http_request& r) {
    const nlohmann::json body = r.json_object();
    if (recording_) throw sdk::http_error(409, "recording in progress", recording_->template_name);
    if (!body.contains("template") || !body.at("template").is_string())
      throw sdk::http_error(422, "invalid recording", "template: is required (a string)");
    const std::string name = body.at("template").get<std::string>();
    if (!valid_class_name(name))
      throw sdk::http_error(422, "invalid recording",
                            "template: must be 1 to 64 characters of A-Z a-z 0-9 . _ -");
    const nlohmann::json mode_value = body.contains("mode") ? body.at("mode") : nlohmann::json("next");
    if (mode_value != "next" && mode_value != "manual")
      throw sdk::http_error(422, "invalid recording", "mode: must be \"next\" or \"manual\"");
    check_room(classes_, name, 1);  // a recording that could not be kept is refused now
    const std::string mode = mode_value.get<std::string>();
    recording_ = recording{name, mode == "manual", {}};
    abandoned_.reset();
    return sdk::http_response::json({{"recording", {{"template", name}, {"mode", mode}}}}, 202);
  });
  rest().add("POST", "/api/recordings/stop", true, [this](const sdk::http_request&) {
    if (!recording_) {
      if (abandoned_) throw sdk::http_error(409, "recording abandoned", *abandoned_);
      throw sdk::http_error(409, "no recording in progress");
    }
    recording rec = std::move(*recording_);
    recording_.reset();
    if (!rec.manual) return sdk::http_response::json({{"stopped", rec.template_name}, {"example", nullptr}});
    if (rec.frames.size() < 3)
      throw sdk::http_error(422, "recording too short", fmt::format("{} samples", rec.frames.size()));
    gesture_example e;
    e.sample = extract_gesture(rec.frames, settings_.features);
    add_example(rec.template_name, std::move(e));
    const auto& c = find_class(rec.template_name);
    return sdk::http_response::json({{"stopped", rec.template_name}, {"example", c.examples.back().id}}, 201);
  });
}

void recognizer_stage::emit(const gesture_report& r) {
  std::vector<mar_gesture_candidate> candidates;
  for (const auto& c : r.candidates) candidates.push_back({c.name.c_str(), c.distance, c.threshold});
  mar_gesture_event e{};
  e.t = r.t;
  e.kind = r.kind;
  e.name = r.name.empty() ? nullptr : r.name.c_str();
  e.distance = r.distance;
  e.threshold = r.threshold;
  e.start_t = r.start_t;
  e.end_t = r.end_t;
  e.progress = r.progress;
  e.speed = r.var.speed;
  e.duration = r.var.duration;
  e.amplitude = r.var.amplitude;
  for (int k = 0; k < 3; ++k) e.orientation[k] = r.var.orientation[k];
  e.sub_segments = r.sub_segments;
  e.candidate_count = static_cast<uint32_t>(candidates.size());
  e.candidates = candidates.empty() ? nullptr : candidates.data();
  host().emit(e);
  switch (r.kind) {
    case MAR_GESTURE_RECOGNIZED:
      host().count("recognized");
      break;
    case MAR_GESTURE_REJECTED:
      host().count("rejected");
      break;
    case MAR_GESTURE_PARTIAL:
      host().count("partial");
      break;
    default:
      break;
  }
}

mar_status recognizer_stage::process(const mar_message& m) {
  if (m.type != MAR_MSG_MOTION || m.as.motion == nullptr) return MAR_DROPPED;
  const motion_frame f = frame_from_motion(*m.as.motion);
  if (recording_ && recording_->manual) {
    if (recording_->frames.size() < settings_.limits.samples_per_example) {
      recording_->frames.push_back(f);
    } else {
      // A recording nobody stopped: dropped rather than grown without end.
      abandoned_ = fmt::format(
          "the recording of \"{}\" passed {} samples (limits.samples_per_example) and "
          "was dropped",
          recording_->template_name, settings_.limits.samples_per_example);
      host().warn(*abandoned_);
      host().count("recordings_abandoned");
      recording_.reset();
    }
  }
  // A new stream (a replay's next pass): the gesture in progress ended with the last sample.
  std::vector<gesture_report> reports;
  if (m.as.motion->flags & MAR_MOTION_DISCONTINUITY) reports = live_->flush();
  for (gesture_report& r : live_->push(f)) reports.push_back(std::move(r));
  bool recorded = false;  // the gesture just ended became a recording's example
  for (const gesture_report& r : reports) {
    if (r.kind == MAR_GESTURE_END && recording_ && !recording_->manual && r.sample) {
      gesture_example e;
      e.sample = *r.sample;
      const std::string name = recording_->template_name;
      recording_.reset();
      recorded = true;
      try {
        add_example(name, std::move(e));
        host().info(fmt::format("recorded an example of \"{}\"", name));
      } catch (const sdk::http_error& x) {
        host().warn(fmt::format("the recorded example of \"{}\" was not kept: {} ({})", name, x.error_text(),
                                x.detail().is_string() ? x.detail().get<std::string>() : std::string()));
      } catch (const std::exception& x) {
        host().error(fmt::format("the recorded example of \"{}\" could not be saved: {}", name, x.what()));
      }
    }
    emit(r);
    if (r.kind == MAR_GESTURE_RECOGNIZED && r.sample && !recorded &&
        worth_adopting(r.candidates, settings_.training))
      adopt(r);
  }
  return MAR_OK;
}

std::string recognizer_stage::fresh_example_id(const gesture_class& c, char prefix) {
  for (;;) {
    std::string id = fmt::format("{}{}", prefix, next_example_++);
    if (std::none_of(c.examples.begin(), c.examples.end(),
                     [&](const gesture_example& x) { return x.id == id; }))
      return id;
  }
}

void recognizer_stage::adopt(const gesture_report& r) {
  std::vector<gesture_class> next = classes_;
  gesture_class* c = find_in(next, r.name);
  if (!c) return;
  gesture_example e;
  e.id = fresh_example_id(*c, 'a');
  e.sample = *r.sample;
  adopt_recognition(*c, std::move(e), settings_.training, settings_.dtw);
  try {
    commit(std::move(next));
  } catch (const std::exception& x) {
    host().warn(fmt::format("a recognition of \"{}\" was not adopted: {}", r.name, x.what()));
    return;
  }
  host().debug(fmt::format("kept a recognition of \"{}\" as a recent example", r.name));
}

void recognizer_stage::stop() {
  for (const gesture_report& r : live_->flush()) emit(r);
}

MARIONETTE_DEFINE_PLUGIN(recognizer_plugin_entry, "marionette-recognizer", "1.0.0", recognizer_stage)

}  // namespace marionette::recognizer
