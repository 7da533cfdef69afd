// The plugin entry: ABI version, the four stage descriptors, and params schemas that stay
// inside the subset the daemon validates (objects closed, every optional property defaulted).
#include "sensor/plugin.hpp"

#include <marionette/plugin.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace marionette::sensor {
namespace {

const mar_stage_factory& factory() {
  return *static_cast<const mar_stage_factory*>(
      sensor_plugin_entry()->get_factory(MARIONETTE_STAGE_FACTORY_ID));
}

TEST(SensorPlugin, EntryAndDescriptors) {
  const mar_plugin_entry* entry = sensor_plugin_entry();
  EXPECT_EQ(entry->abi.major, static_cast<uint32_t>(MARIONETTE_ABI_MAJOR));
  EXPECT_EQ(entry->abi.minor, static_cast<uint32_t>(MARIONETTE_ABI_MINOR));
  EXPECT_STREQ(entry->name, "marionette-sensors");
  EXPECT_EQ(entry->get_factory("something/else"), nullptr);
  std::set<std::string> ids;
  for (uint32_t i = 0; i < factory().count(&factory()); ++i) {
    const mar_stage_descriptor* d = factory().descriptor(&factory(), i);
    ids.insert(d->id);
    EXPECT_EQ(d->kind, MAR_KIND_SENSOR);
    EXPECT_EQ(d->accepts, 0u);
    EXPECT_EQ(d->emits, MAR_MASK(MAR_MSG_IMU));
  }
  EXPECT_EQ(ids, (std::set<std::string>{"sensor.tcp", "sensor.udp", "sensor.serial", "sensor.replay"}));
}

void check_schema(const nlohmann::json& schema, const std::string& where) {
  static const std::set<std::string> allowed{"type",
                                             "properties",
                                             "required",
                                             "additionalProperties",
                                             "default",
                                             "enum",
                                             "const",
                                             "minimum",
                                             "maximum",
                                             "exclusiveMinimum",
                                             "exclusiveMaximum",
                                             "minLength",
                                             "maxLength",
                                             "pattern",
                                             "items",
                                             "minItems",
                                             "maxItems",
                                             "oneOf",
                                             "format",
                                             "description"};
  ASSERT_TRUE(schema.is_object()) << where;
  for (const auto& [key, value] : schema.items()) EXPECT_TRUE(allowed.count(key)) << where << ": " << key;
  if (schema.value("type", "") == "object") {
    EXPECT_EQ(schema.value("additionalProperties", nlohmann::json(true)), false) << where;
    const auto required = schema.value("required", nlohmann::json::array());
    for (const auto& [name, property] : schema.at("properties").items()) {
      const bool is_required = std::find(required.begin(), required.end(), name) != required.end();
      if (!is_required) {
        EXPECT_TRUE(property.contains("default")) << where << "." << name;
      }
      check_schema(property, where + "." + name);
    }
  }
  if (schema.contains("oneOf"))
    for (const auto& option : schema.at("oneOf")) check_schema(option, where + ".oneOf");
}

TEST(SensorPlugin, ParamsSchemasUseTheSupportedSubset) {
  for (uint32_t i = 0; i < factory().count(&factory()); ++i) {
    const mar_stage_descriptor* d = factory().descriptor(&factory(), i);
    const auto schema = nlohmann::json::parse(d->params_schema, nullptr, false);
    ASSERT_FALSE(schema.is_discarded()) << d->id << ": " << d->params_schema;
    EXPECT_EQ(schema.at("type"), "object") << d->id;
    check_schema(schema, d->id);
    EXPECT_TRUE(schema.at("properties").contains("record")) << d->id;
    EXPECT_TRUE(schema.at("properties").contains("format")) << d->id;
  }
}

}  // namespace
}  // namespace marionette::sensor
