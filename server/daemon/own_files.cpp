#include "daemon/own_files.hpp"

#include <system_error>

namespace marionette::daemon {

namespace fs = std::filesystem;

namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

fs::path running_executable() {
  std::error_code ec;
  auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

}  // namespace

own_files find_own_files(const fs::path& executable) {
  const fs::path exe = executable.empty() ? running_executable() : executable;
  own_files found;
  if (exe.empty()) return found;
  const fs::path bin = exe.parent_path();
  // Installed: the layout cmake --install made, relative to bin/.
#ifdef MARIONETTE_PLUGIN_DIR_FROM_BIN
  if (const auto dir = (bin / MARIONETTE_PLUGIN_DIR_FROM_BIN).lexically_normal(); is_dir(dir))
    found.plugin_dir = dir;
#endif
#ifdef MARIONETTE_WEB_DIR_FROM_BIN
  if (const auto dir = (bin / MARIONETTE_WEB_DIR_FROM_BIN).lexically_normal(); is_dir(dir))
    found.web_root = dir;
#endif
  // A build tree (its CMakeCache.txt beside bin/): modules in build/plugins, the viewer in the
  // source tree it was configured from.
  const fs::path tree = bin.parent_path();
  std::error_code ec;
  if (!fs::exists(tree / "CMakeCache.txt", ec)) return found;
  if (found.plugin_dir.empty() && is_dir(tree / "plugins")) found.plugin_dir = tree / "plugins";
#ifdef MARIONETTE_BUILD_TREE_WEB_DIR
  if (found.web_root.empty() && is_dir(MARIONETTE_BUILD_TREE_WEB_DIR))
    found.web_root = MARIONETTE_BUILD_TREE_WEB_DIR;
#endif
  return found;
}

}  // namespace marionette::daemon
