// Fuzzes request bodies at depth, as the daemon reads them: the host's byte scan for the nesting
// limit (run on every JSON body before routing) and the SDK's body parser the stages use. The
// first byte picks a depth (0 to 255 levels, times 300 when its top bit is set: up to 38,000)
// and a bracket kind; the rest is wrapped in that many arrays or objects. Invariants: on any
// text the parser accepts, the scan says "too deep" exactly when the document nests deeper
// than the limit; the SDK parser refuses (400) exactly those and malformed text; an error
// message describes, never serialises, the value it is about.
#include <marionette/json_limits.hpp>
#include <marionette/sdk.hpp>

#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

using namespace marionette::sdk;
using nlohmann::json;

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

// The nesting depth of a parsed document, walked with a stack (never recursively).
size_t depth_of(const json& root) {
  size_t deepest = 0;
  std::vector<std::pair<const json*, size_t>> todo{{&root, 0}};
  while (!todo.empty()) {
    auto [value, depth] = todo.back();
    todo.pop_back();
    if (!value->is_structured()) continue;
    deepest = std::max(deepest, depth + 1);
    for (const auto& child : *value) todo.emplace_back(&child, depth + 1);
  }
  return deepest;
}

std::string wrapped(const uint8_t* data, size_t size) {
  if (size == 0) return {};
  const unsigned pick = data[0];
  const size_t depth = (pick & 0x80) ? (pick & 0x7f) * 300u : (pick & 0x7f) * 2u;
  const bool objects = (pick & 1) != 0;
  std::string inner(reinterpret_cast<const char*>(data + 1), size - 1);
  std::string out;
  out.reserve(inner.size() + depth * 8);
  for (size_t i = 0; i < depth; ++i) out += objects ? "{\"k\":" : "[";
  out += inner.empty() ? "0" : inner;
  for (size_t i = 0; i < depth; ++i) out += objects ? "}" : "]";
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string body = wrapped(data, size);
  const bool too_deep = json_nests_deeper_than(body, json_max_depth);

  const json dom = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (!dom.is_discarded()) require(too_deep == (depth_of(dom) > json_max_depth));

  const http_request request{"POST", "/api/x", body, "application/json", {}};
  try {
    const json parsed = request.json();
    require(!too_deep && !dom.is_discarded());
    require(parsed == dom);
    const std::string described = describe_json(parsed);
    require(described.size() <= 48 || !parsed.is_structured());
  } catch (const http_error& e) {
    require(e.status() == 400);
    require(too_deep ? e.error_text() == "JSON nested too deeply" : e.error_text() == "invalid JSON");
    // The reason is printable: it can be written into the error body as it is.
    const std::string why = e.detail().is_string() ? e.detail().get<std::string>() : "";
    for (char c : why)
      require(static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) <= 0x7e);
  }
  return 0;
}
