// Where the daemon's own modules and viewer are, found from the executable's location so that an
// installed daemon (prefix/bin, prefix/lib/marionette/plugins, prefix/share/marionette/web) and
// one run from its build tree (build/bin, build/plugins, the source tree's web/) both work from
// any working folder.
#pragma once

#include <filesystem>

namespace marionette::daemon {

struct own_files {
  std::filesystem::path plugin_dir;  // empty when none was found
  std::filesystem::path web_root;    // empty when none was found
};

// Looks next to `executable` (by default the running one, /proc/self/exe).
own_files find_own_files(const std::filesystem::path& executable = {});

}  // namespace marionette::daemon
