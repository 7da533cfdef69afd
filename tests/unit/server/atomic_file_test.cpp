#include <marionette/atomic_file.hpp>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The pid of a process that has exited and been reaped, so it is not running.
pid_t finished_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  return child;
}

TEST(AtomicFile, WritesReplaceTheWholeFileAndLeaveNoTemporary) {
  const fs::path dir = fs::path(::testing::TempDir()) / "marionette-atomic-write";
  fs::remove_all(dir);
  marionette::sdk::write_file_atomically(dir / "store.json", "{\"a\": 1}");
  marionette::sdk::write_file_atomically(dir / "store.json", "{}");
  EXPECT_EQ(read_all(dir / "store.json"), "{}");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemovedOthersKept) {
  const fs::path dir = fs::path(::testing::TempDir()) / "marionette-atomic-stale";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string dead = std::to_string(finished_pid());
  const std::string live = std::to_string(::getpid());
  const std::vector<std::string> names{".mappings.json.tmp." + dead + ".0",
                                       ".templates.json.tmp." + dead + ".7",
                                       ".mappings.json.tmp." + live + ".1",
                                       "mappings.json",
                                       ".hidden",
                                       ".x.tmp.notapid.1"};
  for (const std::string& name : names) std::ofstream(dir / name) << "x";
  EXPECT_EQ(marionette::sdk::remove_stale_temporaries(dir), 2u);
  EXPECT_FALSE(fs::exists(dir / (".mappings.json.tmp." + dead + ".0")));
  EXPECT_FALSE(fs::exists(dir / (".templates.json.tmp." + dead + ".7")));
  EXPECT_TRUE(fs::exists(dir / (".mappings.json.tmp." + live + ".1")));  // a writer still running
  EXPECT_TRUE(fs::exists(dir / "mappings.json"));
  EXPECT_TRUE(fs::exists(dir / ".hidden"));
  EXPECT_TRUE(fs::exists(dir / ".x.tmp.notapid.1"));
  EXPECT_EQ(marionette::sdk::remove_stale_temporaries(dir / "missing"), 0u);
  fs::remove_all(dir);
}

}  // namespace
