#include "http/router.hpp"

#include <gtest/gtest.h>

using marionette::http::percent_decode;
using table = marionette::http::router<int>;

TEST(Router, MatchesLiteralAndParameterSegments) {
  table t;
  t.add("GET", "/api/templates", false, "", 1);
  t.add("POST", "/api/templates", true, "application/json", 2);
  t.add("GET", "/api/templates/{name}", false, "", 3);
  t.add("POST", "/api/templates/{name}/examples", true, "", 4);

  auto m = t.find("GET", "/api/templates");
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.found->handler, 1);
  m = t.find("POST", "/api/templates/");  // a trailing slash is the same path
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.found->handler, 2);
  m = t.find("GET", "/api/templates/punch%20left");
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.found->handler, 3);
  ASSERT_EQ(m.params.size(), 1u);
  EXPECT_EQ(m.params[0].first, "name");
  EXPECT_EQ(m.params[0].second, "punch left");
  m = t.find("POST", "/api/templates/kick/examples");
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.found->handler, 4);
  EXPECT_EQ(m.params[0].second, "kick");
}

TEST(Router, TellsNotFoundFromMethodNotAllowed) {
  table t;
  t.add("GET", "/api/mappings/{id}", false, "", 1);
  t.add("PUT", "/api/mappings/{id}", true, "", 2);
  t.add("DELETE", "/api/mappings/{id}", true, "", 3);
  auto m = t.find("POST", "/api/mappings/7");
  EXPECT_FALSE(m.found);
  EXPECT_EQ(m.allowed, (std::vector<std::string>{"GET", "PUT", "DELETE"}));
  m = t.find("GET", "/api/mappings/7/extra");
  EXPECT_FALSE(m.found);
  EXPECT_TRUE(m.allowed.empty());
  m = t.find("HEAD", "/api/mappings/7");  // HEAD is served by GET
  ASSERT_TRUE(m.found);
  EXPECT_EQ(m.found->handler, 1);
}

TEST(Router, RefusesMalformedParameters) {
  table t;
  t.add("GET", "/api/clips/{name}", false, "", 1);
  EXPECT_FALSE(t.find("GET", "/api/clips/%zz").found);
  EXPECT_FALSE(t.find("GET", "/api/clips/a%00b").found);
  EXPECT_FALSE(t.find("GET", "/api/clips/%4").found);
}

TEST(PercentDecode, DecodesEscapesAndRefusesBadOnes) {
  EXPECT_EQ(percent_decode("a%2Fb%20c"), "a/b c");
  EXPECT_EQ(percent_decode("plain"), "plain");
  EXPECT_EQ(percent_decode("%"), std::nullopt);
  EXPECT_EQ(percent_decode("%G0"), std::nullopt);
  EXPECT_EQ(percent_decode("x%00"), std::nullopt);
}
