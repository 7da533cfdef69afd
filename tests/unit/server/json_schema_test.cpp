#include "config/json_schema.hpp"

#include <gtest/gtest.h>

using marionette::config::check_schema;
using marionette::config::validate;
using nlohmann::json;

namespace {

std::string error_of(const json& schema, json value, const std::string& path = "params") {
  auto e = validate(schema, value, path);
  return e ? e->path + ": " + e->message : "ok";
}

const json object_schema = json::parse(R"({
  "type": "object", "additionalProperties": false, "required": ["listen"],
  "properties": {
    "listen": {"type": "string", "pattern": "^[^:]+:[0-9]+$"},
    "format": {"enum": ["csv", "json", "binary"], "default": "csv"},
    "kp": {"type": "number", "minimum": 0, "maximum": 10, "default": 0.5},
    "count": {"type": "integer", "exclusiveMinimum": 0, "default": 3},
    "limits": {"type": "object", "additionalProperties": false, "default": {},
               "properties": {"gyro_dps": {"type": "number", "default": 2000}}},
    "tags": {"type": "array", "items": {"type": "string", "minLength": 1}, "maxItems": 2, "default": []}
  }
})");

}  // namespace

TEST(JsonSchema, FillsDefaultsRecursively) {
  json v = {{"listen", "127.0.0.1:9000"}};
  ASSERT_FALSE(validate(object_schema, v, "params"));
  EXPECT_EQ(v["format"], "csv");
  EXPECT_EQ(v["kp"], 0.5);
  EXPECT_EQ(v["count"], 3);
  EXPECT_EQ(v["limits"]["gyro_dps"], 2000);
  EXPECT_EQ(v["tags"], json::array());
}

TEST(JsonSchema, ReportsEachKindOfProblemWithItsPath) {
  EXPECT_EQ(error_of(object_schema, json::object()), "params.listen: is required");
  EXPECT_EQ(error_of(object_schema, {{"listen", 9000}}), "params.listen: expected string, got integer");
  EXPECT_EQ(error_of(object_schema, {{"listen", "nowhere"}}),
            "params.listen: \"nowhere\" does not match the pattern \"^[^:]+:[0-9]+$\"");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"lisen", 1}}), "params.lisen: unknown field");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"format", "xml"}}),
            "params.format: must be one of \"csv\", \"json\", \"binary\", got \"xml\"");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"kp", 11}}), "params.kp: must be <= 10, got 11");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"kp", -1}}), "params.kp: must be >= 0, got -1");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"count", 0}}), "params.count: must be > 0, got 0");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"count", 1.5}}),
            "params.count: expected integer, got number");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"limits", {{"gyro_dps", "fast"}}}}),
            "params.limits.gyro_dps: expected number, got string");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"tags", {"a", ""}}}),
            "params.tags[1]: must be at least 1 characters long");
  EXPECT_EQ(error_of(object_schema, {{"listen", "a:1"}, {"tags", {"a", "b", "c"}}}),
            "params.tags: must have at most 2 items, got 3");
  EXPECT_EQ(error_of(object_schema, json::array()), "params: expected object, got array");
}

TEST(JsonSchema, IntegerValuedNumbersAreIntegers) {
  json v = {{"listen", "a:1"}, {"count", 2.0}};
  EXPECT_FALSE(validate(object_schema, v));
}

TEST(JsonSchema, OneOfPicksTheSingleMatchingForm) {
  const json schema =
      json::parse(R"({"oneOf": [{"enum": ["realtime", "max"]}, {"type": "number", "exclusiveMinimum": 0}]})");
  EXPECT_EQ(error_of(schema, "max"), "ok");
  EXPECT_EQ(error_of(schema, 2.5), "ok");
  EXPECT_EQ(
      error_of(schema, -1, "rate"),
      "rate: matches none of the 2 allowed forms (first: must be one of \"realtime\", \"max\", got -1)");
}

TEST(JsonSchema, RootErrorsNameTheRoot) {
  EXPECT_EQ(error_of(json{{"type", "string"}}, 1, ""), "(root): expected string, got integer");
}

TEST(JsonSchema, CheckSchemaRefusesUnknownKeywordsAndTypes) {
  EXPECT_FALSE(check_schema(object_schema));
  auto e = check_schema(json::parse(R"({"type":"object","properties":{"x":{"type":"float"}}})"));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->path + ": " + e->message, "properties.x.type: unknown type \"float\"");
  e = check_schema(json::parse(R"({"type":"object","$ref":"#/x"})"));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->path + ": " + e->message, "$ref: unsupported schema keyword");
  e = check_schema(json::parse(R"({"type":"string","pattern":"(["})"));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->message, "is not a valid regular expression");
}
