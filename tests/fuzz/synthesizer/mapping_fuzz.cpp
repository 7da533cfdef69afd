// Fuzzes the mapping REST bodies (POST and PUT /api/mappings): any JSON body is either refused
// with an http_error of 400 (shape, type) or 422 (value), or accepted; an accepted mapping
// written out and parsed again is the same mapping (same JSON, same resolved bones).
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <marionette/sdk.hpp>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>

#include "mappings.hpp"

using namespace marionette::synthesizer;
using nlohmann::json;

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

// The bundled clip that the seed mappings name, loaded once.
const motion_database& clips() {
  static const motion_database db = [] {
    motion_database d;
    std::ifstream in(std::string(MARIONETTE_SOURCE_DIR) + "/data/clips/walk.bvh");
    std::stringstream text;
    text << in.rdbuf();
    d.add("walk", text.str(), "folder");
    return d;
  }();
  return db;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const json body = json::parse(std::string_view(reinterpret_cast<const char*>(data), size), nullptr, false);
  if (body.is_discarded()) return 0;
  mapping first;
  try {
    first = parse_mapping(body, clips());
  } catch (const marionette::sdk::http_error& e) {
    require(e.status() == 400 || e.status() == 422);
    return 0;
  }
  const json written = to_json(first);
  mapping second;
  try {
    second = parse_mapping(written, clips());
  } catch (const marionette::sdk::http_error&) {
    std::abort();  // a stored mapping must always be accepted again
  }
  require(to_json(second) == written);
  require(second.bones == first.bones);
  return 0;
}
