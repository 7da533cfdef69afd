// Reading outside JSON under the nesting limit, and naming values in errors.
#include <marionette/json_limits.hpp>

#include <gtest/gtest.h>

using namespace marionette::sdk;
using nlohmann::json;

TEST(JsonLimits, DepthIsCountedOnTheBytesOutsideStrings) {
  EXPECT_FALSE(json_nests_deeper_than("", 0));
  EXPECT_FALSE(json_nests_deeper_than("42", 0));
  EXPECT_TRUE(json_nests_deeper_than("[]", 0));
  EXPECT_FALSE(json_nests_deeper_than("[[],{}]", 2));
  EXPECT_TRUE(json_nests_deeper_than("[[],{\"a\":[]}]", 2));
  EXPECT_FALSE(json_nests_deeper_than(R"(["[[[[", "\"[[[", {"k[": "{{"}])", 2));  // brackets in strings
  EXPECT_FALSE(json_nests_deeper_than(R"(["\\", [1]])", 2));  // an escaped backslash ends no string early
  EXPECT_TRUE(json_nests_deeper_than(R"(["\\", [[1]]])", 2));
  const std::string at_limit = std::string(64, '[') + std::string(64, ']');
  EXPECT_FALSE(json_nests_deeper_than(at_limit, json_max_depth));
  EXPECT_TRUE(json_nests_deeper_than("[" + at_limit + "]", json_max_depth));
}

TEST(JsonLimits, ParseRefusesTooDeepAndReportsBadSyntax) {
  EXPECT_EQ(parse_json(R"({"a": [1, 2]})"), (json{{"a", {1, 2}}}));
  const std::string deep = std::string(150000, '[') + std::string(150000, ']');
  try {
    parse_json(deep);
    FAIL() << "no throw";
  } catch (const json_too_deep& e) {
    EXPECT_STREQ(e.what(), "JSON nested deeper than 64 levels");
    EXPECT_EQ(e.limit(), 64u);
  }
  EXPECT_THROW(parse_json("{\"a\": }"), json::parse_error);
  EXPECT_TRUE(parse_json_or_discarded(deep).is_discarded());
  EXPECT_TRUE(parse_json_or_discarded("{").is_discarded());
  EXPECT_EQ(parse_json_or_discarded("[1]"), json::array({1}));
}

TEST(JsonLimits, ValuesAreDescribedNeverDumped) {
  EXPECT_EQ(describe_json(json(3)), "3");
  EXPECT_EQ(describe_json(json(nullptr)), "null");
  EXPECT_EQ(describe_json(json("csv")), "\"csv\"");
  EXPECT_EQ(describe_json(json(std::string(100, 'x'))), "\"" + std::string(40, 'x') + "\"...");
  EXPECT_EQ(describe_json(json::array({1, 2, 3})), "an array of 3");
  EXPECT_EQ(describe_json(json{{"a", 1}}), "an object of 1 fields");
  json deep = json::array();
  for (int i = 0; i < 100000; ++i) deep = json::array({std::move(deep)});
  EXPECT_EQ(describe_json(deep), "an array of 1");  // dump() of it would recurse 100,000 deep
}
