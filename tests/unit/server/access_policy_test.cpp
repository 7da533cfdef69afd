// The Host and Origin rules and the token comparison (docs/api.md, "Security").
#include "http/access_policy.hpp"

#include <gtest/gtest.h>

using namespace marionette::http;

namespace {

const access_rules rules{{"marionette.lan"}, {"https://studio.example", "http://tablet.lan:8080/"}};

bool host_ok(const char* host) { return !refuse_host(host, rules); }
bool origin_ok(const char* origin, const char* host = "127.0.0.1:8080") {
  return !refuse_origin(true, origin, host, rules);
}

}  // namespace

TEST(AccessPolicy, HostsThatAreAddressesLoopbackNamesOrListedPass) {
  for (const char* h : {"127.0.0.1", "127.0.0.1:8080", "10.0.0.7:80", "[::1]:8080", "[fe80::1]", "localhost",
                        "localhost:8080", "LOCALHOST", "localhost.:1", "viewer.localhost:8080",
                        "marionette.lan", "Marionette.LAN:8080", ""})
    EXPECT_TRUE(host_ok(h)) << h;
  for (const char* h :
       {"evil.example", "evil.example:8080", "localhost.evil.example", "evillocalhost", "127.0.0.1.nip.io",
        "marionette.lan.evil.example", "[::1", "[evil]:80", "::1", "host:port", "a b", "x@127.0.0.1"})
    EXPECT_FALSE(host_ok(h)) << h;
  EXPECT_EQ(*refuse_host("evil.example:8080", rules),
            "host \"evil.example\" is not this daemon's: use its IP address or localhost, or add the name to "
            "server.allowed_hosts");
  EXPECT_EQ(*refuse_host("[::1", rules), "malformed Host header");
}

TEST(AccessPolicy, OriginsThatAreLoopbackTheDaemonsOwnOrListedPass) {
  EXPECT_FALSE(refuse_origin(false, "", "127.0.0.1:8080", rules));  // no Origin: a game, curl
  for (const char* o : {"http://127.0.0.1:8080", "http://127.0.0.1", "http://127.8.9.10:3000",
                        "https://[::1]:1", "http://localhost:5173", "http://app.localhost",
                        "https://studio.example", "HTTPS://Studio.Example", "http://tablet.lan:8080"})
    EXPECT_TRUE(origin_ok(o)) << o;
  // The daemon's own origin when it is reached by its LAN address.
  EXPECT_TRUE(origin_ok("http://192.168.1.5:8080", "192.168.1.5:8080"));
  for (const char* o : {"http://evil.example", "null", "http://127.0.0.1.evil.example",
                        "https://studio.example:444", "http://tablet.lan", "file://", "127.0.0.1",
                        "http://user@127.0.0.1", "http://[::1", "http://192.168.1.5:8080"})
    EXPECT_FALSE(origin_ok(o)) << o;
  EXPECT_EQ(*refuse_origin(true, "http://evil.example", "127.0.0.1:8080", rules),
            "origin \"http://evil.example\" may not call this daemon: add it to server.allowed_origins");
}

TEST(AccessPolicy, TokensCompareExactlyAndTheBearerSchemeInAnyCase) {
  EXPECT_TRUE(token_matches("s3cret-token", "s3cret-token"));
  for (const char* wrong : {"", "s3cret-toke", "s3cret-tokenn", "S3CRET-TOKEN", "s3cret-tokeN"})
    EXPECT_FALSE(token_matches(wrong, "s3cret-token")) << wrong;
  EXPECT_FALSE(token_matches(std::string_view("s3cret-token\0", 13), "s3cret-token"));
  EXPECT_FALSE(token_matches("s3cret-tokens3cret-token", "s3cret-token"));  // a repeat is not the token
  EXPECT_FALSE(token_matches("", ""));  // no token configured is handled before, never matched
  EXPECT_TRUE(bearer_matches("Bearer s3cret-token", "s3cret-token"));
  EXPECT_TRUE(bearer_matches("bearer s3cret-token", "s3cret-token"));
  EXPECT_TRUE(bearer_matches("BEARER   s3cret-token ", "s3cret-token"));
  for (const char* wrong : {"s3cret-token", "Bearers3cret-token", "Basic s3cret-token", "Bearer", "Bearer ",
                            "Bearer s3cret", "Token s3cret-token"})
    EXPECT_FALSE(bearer_matches(wrong, "s3cret-token")) << wrong;
}

TEST(AccessPolicy, MediaTypesCompareWithoutParametersInAnyCase) {
  for (const char* t :
       {"application/json", "Application/JSON", "application/json; charset=utf-8", " application/json "})
    EXPECT_TRUE(media_type_is(t, "application/json")) << t;
  for (const char* t : {"", "text/plain", "application/jsonp", "application/x-www-form-urlencoded",
                        "multipart/form-data; boundary=x", "application/json-seq"})
    EXPECT_FALSE(media_type_is(t, "application/json")) << t;
}
