#include "registry/registry.hpp"

#include <dlfcn.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "config/json_schema.hpp"

namespace marionette::registry {

using nlohmann::json;

std::string_view to_string(module_status s) {
  switch (s) {
    case module_status::ok:
      return "ok";
    case module_status::not_found:
      return "not_found";
    case module_status::load_failed:
      return "load_failed";
    case module_status::missing_entry:
      return "missing_entry";
    case module_status::incompatible_abi:
      return "incompatible_abi";
    case module_status::init_failed:
      return "init_failed";
    case module_status::no_factory:
      return "no_factory";
  }
  return "unknown";
}

std::string_view to_string(stage_type_status s) {
  switch (s) {
    case stage_type_status::ok:
      return "ok";
    case stage_type_status::duplicate:
      return "duplicate";
    case stage_type_status::overridden:
      return "overridden";
    case stage_type_status::bad_schema:
      return "bad_schema";
  }
  return "unknown";
}

std::string_view to_string(mar_stage_kind k) {
  switch (k) {
    case MAR_KIND_SENSOR:
      return "sensor";
    case MAR_KIND_FUSION:
      return "fusion";
    case MAR_KIND_RECOGNIZER:
      return "recognizer";
    case MAR_KIND_SYNTHESIZER:
      return "synthesizer";
    case MAR_KIND_SINK:
      return "sink";
  }
  return "unknown";
}

std::string_view to_string(mar_message_type t) {
  switch (t) {
    case MAR_MSG_IMU:
      return "imu";
    case MAR_MSG_MOTION:
      return "motion";
    case MAR_MSG_GESTURE:
      return "gesture";
    case MAR_MSG_POSE:
      return "pose";
  }
  return "unknown";
}

json message_type_names(uint32_t mask) {
  json names = json::array();
  for (const auto t : {MAR_MSG_IMU, MAR_MSG_MOTION, MAR_MSG_GESTURE, MAR_MSG_POSE})
    if (mask & MAR_MASK(t)) names.push_back(to_string(t));
  return names;
}

bool abi_compatible(mar_version plugin) {
  return plugin.major == MARIONETTE_ABI_MAJOR && plugin.minor <= MARIONETTE_ABI_MINOR;
}

registry::~registry() {
  for (auto it = modules_.rbegin(); it != modules_.rend(); ++it) {
    module_record& m = **it;
    if (m.status == module_status::ok && m.entry && m.entry->deinit) m.entry->deinit();
    if (m.handle) ::dlclose(m.handle);
  }
}

module_record& registry::create_record(std::string origin) {
  // Records live at a stable address from the start: stage types point at their module.
  modules_.push_back(std::make_unique<module_record>());
  modules_.back()->origin = std::move(origin);
  return *modules_.back();
}

const module_record& registry::report(const module_record& m) const {
  if (m.status == module_status::ok) {
    spdlog::info("plugin {} {} from {}: {} stage(s)", m.name, m.version, m.origin, m.stage_ids.size());
  } else {
    spdlog::warn("plugin {}: {}: {}", m.origin, to_string(m.status), m.reason);
  }
  return m;
}

void registry::read_factory(module_record& m) {
  const auto* entry = m.entry;
  m.name = entry->name ? entry->name : "";
  m.version = entry->version ? entry->version : "";
  m.abi = entry->abi;
  if (!abi_compatible(entry->abi)) {
    m.status = module_status::incompatible_abi;
    m.reason = fmt::format("built for ABI {}.{}, host has {}.{} (major must match, minor must not be newer)",
                           entry->abi.major, entry->abi.minor, MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR);
    return;
  }
  if (entry->init && !entry->init(m.origin.c_str())) {
    m.status = module_status::init_failed;
    m.reason = "init() returned false";
    return;
  }
  m.factory = entry->get_factory
                  ? static_cast<const mar_stage_factory*>(entry->get_factory(MARIONETTE_STAGE_FACTORY_ID))
                  : nullptr;
  if (!m.factory) {
    m.status = module_status::no_factory;
    m.reason = fmt::format("get_factory(\"{}\") returned nothing", MARIONETTE_STAGE_FACTORY_ID);
    if (entry->deinit) entry->deinit();
    return;
  }
  const uint32_t n = m.factory->count(m.factory);
  for (uint32_t i = 0; i < n; ++i) {
    const mar_stage_descriptor* d = m.factory->descriptor(m.factory, i);
    if (!d || !d->id) continue;
    auto t = std::make_unique<stage_type>();
    t->id = d->id;
    t->kind = d->kind;
    t->version = d->version ? d->version : "";
    t->description = d->description ? d->description : "";
    t->accepts = d->accepts;
    t->emits = d->emits;
    t->index = i;
    t->module = &m;
    try {
      t->schema = json::parse(d->params_schema && *d->params_schema ? d->params_schema : "{}");
      if (auto e = config::check_schema(t->schema)) {
        t->status = stage_type_status::bad_schema;
        t->reason = fmt::format("params_schema: {}: {}", e->path, e->message);
      }
    } catch (const json::exception& e) {
      t->status = stage_type_status::bad_schema;
      t->reason = fmt::format("params_schema is not valid JSON: {}", e.what());
    }
    if (t->status == stage_type_status::ok) claim_id(*t);
    if (t->status != stage_type_status::ok)
      spdlog::warn("plugin {}: stage {}: {}: {}", m.origin, t->id, to_string(t->status), t->reason);
    m.stage_ids.push_back(t->id);
    types_.push_back(std::move(t));
  }
}

// The first module to offer an id keeps it. A shipped id goes to a later module only when the
// config asks for it: a plugin named like a built-in stage must not replace it by accident.
void registry::claim_id(stage_type& t) {
  stage_type* holder = nullptr;
  for (const auto& other : types_)
    if (other->id == t.id && other->status == stage_type_status::ok) holder = other.get();
  if (!holder) return;
  if (holder->module->shipped && !t.module->shipped && overrides_.contains(t.id)) {
    holder->status = stage_type_status::overridden;
    holder->reason = fmt::format("replaced by {} (plugin_overrides)", t.module->origin);
    spdlog::warn("plugin {}: stage {} replaces the shipped one from {} (plugin_overrides)", t.module->origin,
                 t.id, holder->module->origin);
    return;
  }
  t.status = stage_type_status::duplicate;
  t.reason = fmt::format("stage \"{}\" is already provided by {}", t.id, holder->module->origin);
  if (holder->module->shipped)
    t.reason += fmt::format(
        ", one of Marionette's own stages: give yours a vendor-prefixed id (e.g. org.example.{}), or list "
        "\"{}\" in the config's plugin_overrides to replace the shipped one",
        t.id.substr(t.id.rfind('.') + 1), t.id);
}

const module_record& registry::load(const std::filesystem::path& file, bool shipped) {
  module_record& m = create_record(file.string());
  m.shipped = shipped;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    m.status = module_status::not_found;
    m.reason = "no such file";
    return report(m);
  }
  // RTLD_LOCAL keeps each module's symbols to itself; RTLD_NOW reports missing symbols here.
  m.handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!m.handle) {
    m.status = module_status::load_failed;
    const char* why = ::dlerror();
    m.reason = why ? why : "dlopen failed";
    return report(m);
  }
  m.entry = static_cast<const mar_plugin_entry*>(::dlsym(m.handle, MARIONETTE_ENTRY_SYMBOL));
  if (!m.entry) {
    m.status = module_status::missing_entry;
    m.reason = fmt::format("the module does not export {}", MARIONETTE_ENTRY_SYMBOL);
    return report(m);
  }
  if (m.entry->struct_size < offsetof(mar_plugin_entry, get_factory) + sizeof(m.entry->get_factory)) {
    m.status = module_status::incompatible_abi;
    m.reason = fmt::format("entry struct_size {} is too small", m.entry->struct_size);
    return report(m);
  }
  read_factory(m);
  return report(m);
}

const module_record& registry::add_static(const mar_plugin_entry* entry, std::string_view origin) {
  module_record& m = create_record(fmt::format("static:{}", origin));
  m.entry = entry;
  if (!entry) {
    m.status = module_status::missing_entry;
    m.reason = "null entry";
    return report(m);
  }
  read_factory(m);
  return report(m);
}

void registry::scan(const std::vector<std::filesystem::path>& dirs, bool shipped) {
  for (const auto& dir : dirs) {
    std::error_code ec;
    // --plugin-dir often names the config's own directory again; its modules load once.
    const auto canonical = std::filesystem::weakly_canonical(dir, ec);
    if (!ec && !scanned_dirs_.insert(canonical).second) {
      spdlog::debug("plugin directory {} already scanned", dir.string());
      continue;
    }
    if (!std::filesystem::is_directory(dir, ec)) {
      module_record& m = create_record(dir.string());
      m.status = module_status::not_found;
      m.reason = "plugin directory does not exist";
      report(m);
      continue;
    }
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.is_regular_file() && e.path().extension() == ".so") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) load(f, shipped);
  }
}

const stage_type* registry::find(std::string_view id) const {
  for (const auto& t : types_)
    if (t->id == id && t->status == stage_type_status::ok) return t.get();
  return nullptr;
}

json registry::to_json() const {
  json modules = json::array();
  for (const auto& m : modules_) {
    modules.push_back({{"origin", m->origin},
                       {"shipped", m->shipped},
                       {"status", to_string(m->status)},
                       {"reason", m->reason.empty() ? json(nullptr) : json(m->reason)},
                       {"name", m->name},
                       {"version", m->version},
                       {"abi", {{"major", m->abi.major}, {"minor", m->abi.minor}}},
                       {"stages", m->stage_ids}});
  }
  json stages = json::array();
  for (const auto& t : types_) {
    stages.push_back({{"id", t->id},
                      {"kind", to_string(t->kind)},
                      {"version", t->version},
                      {"description", t->description},
                      {"status", to_string(t->status)},
                      {"reason", t->reason.empty() ? json(nullptr) : json(t->reason)},
                      {"module", t->module->origin},
                      {"accepts", message_type_names(t->accepts)},
                      {"emits", message_type_names(t->emits)},
                      {"params_schema", t->schema}});
  }
  return {{"host_abi", {{"major", MARIONETTE_ABI_MAJOR}, {"minor", MARIONETTE_ABI_MINOR}}},
          {"modules", std::move(modules)},
          {"stages", std::move(stages)}};
}

}  // namespace marionette::registry
