#include "daemon/own_files.hpp"

#include <gtest/gtest.h>

namespace fs = std::filesystem;
using marionette::daemon::find_own_files;

// A daemon run from its build tree finds build/plugins and the source tree's viewer, from any
// working folder.
TEST(OwnFiles, ABuildTreeDaemonFindsItsModulesAndViewer) {
  const auto found = find_own_files(fs::path(MARIONETTE_BINARY_DIR) / "bin" / "marionette");
  EXPECT_EQ(found.plugin_dir, fs::path(MARIONETTE_BINARY_DIR) / "plugins");
  EXPECT_EQ(found.web_root, fs::path(MARIONETTE_SOURCE_DIR) / "web");
}

// Installed: prefix/bin beside the module and viewer folders cmake --install made (by default
// prefix/lib/marionette/plugins and prefix/share/marionette/web).
TEST(OwnFiles, AnInstalledDaemonFindsThemBesideItsPrefix) {
  const fs::path prefix = fs::path(::testing::TempDir()) / "marionette-own-files";
  fs::remove_all(prefix);
  fs::create_directories(prefix / "bin");
  const fs::path plugins = (prefix / "bin" / MARIONETTE_PLUGIN_DIR_FROM_BIN).lexically_normal();
  const fs::path web = (prefix / "bin" / MARIONETTE_WEB_DIR_FROM_BIN).lexically_normal();
  fs::create_directories(plugins);
  fs::create_directories(web);
  const auto found = find_own_files(prefix / "bin" / "marionette");
  EXPECT_EQ(found.plugin_dir, plugins);
  EXPECT_EQ(found.web_root, web);
  // Elsewhere, with neither: nothing, rather than a guess.
  const fs::path elsewhere = fs::path(::testing::TempDir()) / "marionette-own-files-none" / "bin";
  fs::create_directories(elsewhere);
  const auto none = find_own_files(elsewhere / "marionette");
  EXPECT_TRUE(none.plugin_dir.empty());
  EXPECT_TRUE(none.web_root.empty());
}
