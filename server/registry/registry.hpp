// The plugin registry: finds stage modules in the plugin directories, loads them with dlopen,
// checks the ABI rule, and records a typed status for every module and stage type. Modules can
// also be registered statically (unit tests, built-in stages) without dlopen.
// Used from the main thread only; lookups after loading are read-only and thread-safe.
#pragma once

#include <marionette/plugin.h>

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace marionette::registry {

enum class module_status {
  ok,
  not_found,         // the file or directory does not exist
  load_failed,       // dlopen refused it (dlerror() in the reason)
  missing_entry,     // no marionette_plugin_entry symbol
  incompatible_abi,  // major differs or minor is newer than the host's
  init_failed,       // init() returned false
  no_factory,        // get_factory(MARIONETTE_STAGE_FACTORY_ID) returned NULL
};

enum class stage_type_status {
  ok,
  duplicate,   // another module already provides this stage id
  overridden,  // a shipped stage that the config lets another module replace (plugin_overrides)
  bad_schema,  // the descriptor's params_schema is not valid (reason says where)
};

std::string_view to_string(module_status s);
std::string_view to_string(stage_type_status s);
std::string_view to_string(mar_stage_kind k);
// "imu", "motion", "gesture", "pose".
std::string_view to_string(mar_message_type t);
// The names of the message types in a MAR_MASK() set, in type order.
nlohmann::json message_type_names(uint32_t mask);

struct module_record;

// One stage type offered by a module.
struct stage_type {
  std::string id;
  mar_stage_kind kind;
  std::string version;
  std::string description;
  nlohmann::json schema;  // parsed params_schema
  uint32_t accepts = 0;
  uint32_t emits = 0;
  uint32_t index = 0;  // in the module's factory
  stage_type_status status = stage_type_status::ok;
  std::string reason;
  const module_record* module = nullptr;
};

// One module (a .so file, or a statically registered entry).
struct module_record {
  std::string origin;    // file path, or "static:<name>"
  bool shipped = false;  // one of the daemon's own modules (found beside its executable)
  module_status status = module_status::ok;
  std::string reason;
  std::string name;
  std::string version;
  mar_version abi{0, 0};
  void* handle = nullptr;  // dlopen handle; null for static modules
  const mar_plugin_entry* entry = nullptr;
  const mar_stage_factory* factory = nullptr;
  std::vector<std::string> stage_ids;
};

// true when a plugin built against `plugin` may be loaded by this host.
bool abi_compatible(mar_version plugin);

class registry {
 public:
  registry() = default;
  ~registry();  // deinit and dlclose every module (only once no stage of theirs lives)
  registry(const registry&) = delete;
  registry& operator=(const registry&) = delete;

  // Loads every *.so in each directory (sorted by name); a directory already scanned (by its
  // canonical path) is skipped. A missing directory is recorded as a module with status not_found.
  // `shipped`: the daemon's own modules, whose stage ids another module may take only when
  // allow_overrides() names them.
  void scan(const std::vector<std::filesystem::path>& dirs, bool shipped = false);
  // Loads one module file.
  const module_record& load(const std::filesystem::path& file, bool shipped = false);
  // Stage ids of shipped modules that modules loaded later may replace (the config's plugin_overrides).
  void allow_overrides(std::set<std::string> ids) { overrides_ = std::move(ids); }
  // Registers an entry linked into the process.
  const module_record& add_static(const mar_plugin_entry* entry, std::string_view origin);

  // The stage type with this id and status ok, or null.
  const stage_type* find(std::string_view id) const;

  const std::vector<std::unique_ptr<module_record>>& modules() const { return modules_; }
  const std::vector<std::unique_ptr<stage_type>>& stage_types() const { return types_; }

  // {"host_abi": {...}, "modules": [...], "stages": [...]}, for GET /api/plugins.
  nlohmann::json to_json() const;

 private:
  module_record& create_record(std::string origin);
  const module_record& report(const module_record& m) const;
  void read_factory(module_record& record);
  void claim_id(stage_type& type);

  std::vector<std::unique_ptr<module_record>> modules_;
  std::vector<std::unique_ptr<stage_type>> types_;
  std::set<std::filesystem::path> scanned_dirs_;
  std::set<std::string> overrides_;
};

}  // namespace marionette::registry
