#include "http/static_files.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace marionette::http;
namespace fs = std::filesystem;

// Outside an anonymous namespace: gtest derives each test from it (-Wsubobject-linkage).
class StaticFilesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this fixture in parallel processes.
    std::string folder = "marionette-static-test-";
    folder.append(::testing::UnitTest::GetInstance()->current_test_info()->name());
    base_ = fs::path(::testing::TempDir()) / folder;
    fs::remove_all(base_);
    fs::create_directories(base_ / "web" / "js");
    write(base_ / "web" / "index.html", "<h1>hi</h1>");
    write(base_ / "web" / "js" / "app.js", "console.log(1)");
    write(base_ / "secret.txt", "do not serve");
  }
  static void write(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }
  response get(const std::string& path, const std::string& etag = "") {
    request req{beast_http::verb::get, path, 11};
    if (!etag.empty()) req.set(beast_http::field::if_none_match, etag);
    return static_files(base_ / "web").serve(req, path);
  }
  fs::path base_;
};

TEST_F(StaticFilesTest, ServesFilesWithTypesAndCaching) {
  auto r = get("/");
  EXPECT_EQ(r.result(), beast_http::status::ok);
  EXPECT_EQ(r.body(), "<h1>hi</h1>");
  EXPECT_EQ(r[beast_http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(r[beast_http::field::cache_control], "no-cache");
  r = get("/js/app.js");
  EXPECT_EQ(r[beast_http::field::content_type], "text/javascript; charset=utf-8");
  const std::string etag(r[beast_http::field::etag]);
  EXPECT_FALSE(etag.empty());
  r = get("/js/app.js", etag);
  EXPECT_EQ(r.result(), beast_http::status::not_modified);
  EXPECT_TRUE(r.body().empty());
}

TEST_F(StaticFilesTest, RefusesEverythingOutsideTheRoot) {
  for (const char* path : {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt",
                           "/js/%2E%2E/%2E%2E/secret.txt", "/..%2fsecret.txt", "/nothing.html"}) {
    const auto r = get(path);
    EXPECT_EQ(r.result(), beast_http::status::not_found) << path;
    EXPECT_EQ(r.body().find("do not serve"), std::string::npos) << path;
  }
  fs::create_symlink(base_ / "secret.txt", base_ / "web" / "link.txt");
  EXPECT_EQ(get("/link.txt").result(), beast_http::status::not_found);
  EXPECT_EQ(get("/a%00b").result(), beast_http::status::bad_request);
}
