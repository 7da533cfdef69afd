#include "registry/registry.hpp"

#include <gtest/gtest.h>

#include "test_stages.hpp"

using marionette::registry::abi_compatible;
using marionette::registry::module_record;
using marionette::registry::module_status;
using marionette::registry::stage_type;
using marionette::registry::stage_type_status;
using plugin_registry = marionette::registry::registry;

namespace {
const std::string broken_dir = std::string(MARIONETTE_BINARY_DIR) + "/tests/broken-plugins/";
const std::string good_dir = std::string(MARIONETTE_BINARY_DIR) + "/tests/plugins/";
}  // namespace

TEST(AbiRule, SameMajorAndMinorNotNewer) {
  EXPECT_TRUE(abi_compatible({MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR}));
  EXPECT_TRUE(abi_compatible({MARIONETTE_ABI_MAJOR, 0}));
  EXPECT_FALSE(abi_compatible({MARIONETTE_ABI_MAJOR, MARIONETTE_ABI_MINOR + 1}));
  EXPECT_FALSE(abi_compatible({MARIONETTE_ABI_MAJOR + 1, 0}));
  EXPECT_FALSE(abi_compatible({MARIONETTE_ABI_MAJOR - 1, MARIONETTE_ABI_MINOR}));
}

TEST(Registry, EachBrokenModuleGetsItsStatus) {
  plugin_registry reg;
  const struct {
    const char* file;
    module_status status;
    const char* reason_start;
  } cases[] = {
      {"broken_no_entry.so", module_status::missing_entry,
       "the module does not export marionette_plugin_entry"},
      {"broken_newer_minor.so", module_status::incompatible_abi, "built for ABI 1.5, host has 1.4"},
      {"broken_other_major.so", module_status::incompatible_abi, "built for ABI 2.0, host has 1.4"},
      {"broken_init_fails.so", module_status::init_failed, "init() returned false"},
      {"broken_no_factory.so", module_status::no_factory,
       "get_factory(\"marionette.stage-factory/1\") returned nothing"},
      {"missing.so", module_status::not_found, "no such file"},
  };
  for (const auto& c : cases) {
    const module_record& m = reg.load(broken_dir + c.file);
    EXPECT_EQ(m.status, c.status) << c.file << ": " << m.reason;
    EXPECT_EQ(m.reason.rfind(c.reason_start, 0), 0u) << c.file << ": " << m.reason;
  }
  EXPECT_EQ(reg.find("test.bad_schema"), nullptr);
}

TEST(Registry, AStageWithAnInvalidSchemaIsRefusedWithTheReason) {
  plugin_registry reg;
  const module_record& m = reg.load(broken_dir + "broken_bad_schema.so");
  EXPECT_EQ(m.status, module_status::ok);
  ASSERT_EQ(reg.stage_types().size(), 1u);
  EXPECT_EQ(reg.stage_types()[0]->status, stage_type_status::bad_schema);
  EXPECT_EQ(reg.stage_types()[0]->reason, "params_schema: properties.x.type: unknown type \"float\"");
  EXPECT_EQ(reg.find("test.bad_schema"), nullptr);
}

TEST(Registry, LoadsAGoodModuleAndListsItsStages) {
  plugin_registry reg;
  reg.scan({good_dir});
  ASSERT_EQ(reg.modules().size(), 1u);
  EXPECT_EQ(reg.modules()[0]->status, module_status::ok);
  EXPECT_EQ(reg.modules()[0]->name, "marionette-test-stages");
  const stage_type* t = reg.find("test.poser");
  ASSERT_NE(t, nullptr);
  EXPECT_EQ(t->kind, MAR_KIND_SYNTHESIZER);
  EXPECT_EQ(t->accepts, MAR_MASK(MAR_MSG_IMU) | MAR_MASK(MAR_MSG_MOTION));
  const auto j = reg.to_json();
  EXPECT_EQ(j["modules"][0]["status"], "ok");
  EXPECT_EQ(j["stages"].size(), 3u);
}

TEST(Registry, ADirectoryNamedTwiceLoadsItsModulesOnce) {
  plugin_registry reg;
  reg.scan({good_dir, std::filesystem::path(good_dir) / ".", good_dir});
  ASSERT_EQ(reg.modules().size(), 1u);
  for (const auto& t : reg.stage_types()) EXPECT_EQ(t->status, stage_type_status::ok) << t->id;
}

TEST(Registry, StaticRegistrationNeedsNoDlopenAndDuplicatesAreRefused) {
  plugin_registry reg;
  reg.add_static(test_stages_entry(), "test-stages");
  reg.add_static(test_stages_entry(), "test-stages-again");
  ASSERT_NE(reg.find("test.source"), nullptr);
  EXPECT_EQ(reg.find("test.source")->module->origin, "static:test-stages");
  size_t duplicates = 0;
  for (const auto& t : reg.stage_types())
    if (t->status == stage_type_status::duplicate) {
      ++duplicates;
      EXPECT_EQ(t->reason.rfind("stage \"" + t->id + "\" is already provided by static:test-stages", 0), 0u);
    }
  EXPECT_EQ(duplicates, 3u);
}

TEST(Registry, AMissingPluginDirectoryIsRecorded) {
  plugin_registry reg;
  reg.scan({"/nonexistent/plugins"});
  ASSERT_EQ(reg.modules().size(), 1u);
  EXPECT_EQ(reg.modules()[0]->status, module_status::not_found);
  EXPECT_EQ(reg.modules()[0]->reason, "plugin directory does not exist");
}

// A module named like one of the daemon's own stages is refused unless the config asks for the
// replacement: a third-party plugin must not change what a shipped stage id means by accident.
TEST(Registry, AShippedStageIdIsReplacedOnlyWhenTheConfigSaysSo) {
  {
    plugin_registry reg;
    reg.scan({good_dir}, true);
    const auto& added = reg.add_static(test_stages_entry(), "third-party");
    EXPECT_EQ(reg.find("test.source")->module->origin, reg.modules()[0]->origin);
    for (const auto& t : reg.stage_types()) {
      if (t->module != &added) continue;
      EXPECT_EQ(t->status, stage_type_status::duplicate) << t->id;
      EXPECT_NE(
          t->reason.find("one of Marionette's own stages: give yours a vendor-prefixed id (e.g. "
                         "org.example." +
                         t->id.substr(5) + "), or list \"" + t->id + "\" in the config's plugin_overrides"),
          std::string::npos)
          << t->reason;
    }
    EXPECT_TRUE(reg.modules()[0]->shipped);
    EXPECT_FALSE(added.shipped);
  }
  plugin_registry reg;
  reg.scan({good_dir}, true);
  reg.allow_overrides({"test.source"});
  const auto& added = reg.add_static(test_stages_entry(), "third-party");
  EXPECT_EQ(reg.find("test.source")->module, &added);
  EXPECT_EQ(reg.find("test.poser")->module, reg.modules()[0].get());
  for (const auto& t : reg.stage_types())
    if (t->id == "test.source" && t->module != &added) {
      EXPECT_EQ(t->status, stage_type_status::overridden);
      EXPECT_EQ(t->reason, "replaced by static:third-party (plugin_overrides)");
    }
  EXPECT_EQ(reg.to_json()["modules"][0]["shipped"], true);
}
