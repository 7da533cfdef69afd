#include "config/path_params.hpp"

#include <gtest/gtest.h>

using marionette::config::resolve_path_params;
using nlohmann::json;

// Only what the schema marks as a path moves, wherever it sits; absolute and empty paths stay.
TEST(PathParams, MarkedPathsResolveAgainstTheConfigFolder) {
  const json schema = json::parse(R"({"type": "object", "properties": {
      "file": {"type": "string", "format": "path"},
      "name": {"type": "string"},
      "dir": {"type": "string", "format": "path"},
      "none": {"type": "string", "format": "path"},
      "inner": {"type": "object", "properties": {"clips": {"type": "string", "format": "path"}}},
      "list": {"type": "array", "items": {"type": "string", "format": "path"}}}})");
  json params =
      json::parse(R"({"file": "../data/a.csv", "name": "../not-a-path", "dir": "/abs/dir", "none": "",
      "inner": {"clips": "clips"}, "list": ["x", "./y/../z"]})");
  resolve_path_params(schema, params, "/home/u/conf");
  EXPECT_EQ(params, json::parse(R"({"file": "/home/u/data/a.csv", "name": "../not-a-path", "dir": "/abs/dir",
      "none": "", "inner": {"clips": "/home/u/conf/clips"}, "list": ["/home/u/conf/x", "/home/u/conf/z"]})"));
}
