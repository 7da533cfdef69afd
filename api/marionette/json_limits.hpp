// JSON from outside the process (request bodies, configs, stored files) read under one nesting
// limit, and values described in error messages without writing them out again.
//
// nlohmann's parser builds deep documents without recursion, but serialising one (dump) and
// every recursive walk over it do recurse: a 150,000-deep array quoted in an error message
// overflowed the stack. Every reader of outside JSON goes through parse_json(), and an error
// names a value with describe_json(), which never serialises a container.
//
// Header-only; the functions are pure and thread-safe.
#pragma once

#include <array>
#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>

namespace marionette::sdk {

// The deepest nesting of arrays and objects any JSON the daemon reads may have (docs/api.md,
// "Security"). Marionette's own documents are at most 6 deep.
inline constexpr std::size_t json_max_depth = 64;

// A document nested deeper than the limit; what() says so and names the limit.
class json_too_deep : public std::runtime_error {
 public:
  explicit json_too_deep(std::size_t limit)
      : std::runtime_error("JSON nested deeper than " + std::to_string(limit) + " levels"), limit_(limit) {}
  std::size_t limit() const noexcept { return limit_; }

 private:
  std::size_t limit_;
};

// True when the arrays and objects of `text` nest deeper than `limit`. A scan of the bytes
// (brackets outside strings), no parse: it costs about as much as reading the text once, so the
// host can apply it to every body before any parser runs. Exact for valid JSON; on invalid JSON
// the parser that follows reports the syntax error.
inline bool json_nests_deeper_than(std::string_view text, std::size_t limit) noexcept {
  // One table lookup per byte: most bytes of a body (digits, commas, letters) are none of these.
  enum : unsigned char { plain, quote, escape, open, close };
  static constexpr auto kinds = [] {
    std::array<unsigned char, 256> k{};
    k['"'] = quote;
    k['\\'] = escape;
    k['['] = k['{'] = open;
    k[']'] = k['}'] = close;
    return k;
  }();
  std::size_t depth = 0;
  bool in_string = false;
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const auto* end = p + text.size();
  for (; p < end; ++p) {
    const unsigned char kind = kinds[*p];
    if (kind == plain) continue;
    if (in_string) {
      if (kind == escape)
        ++p;  // the escaped character cannot end the string
      else if (kind == quote)
        in_string = false;
    } else if (kind == quote) {
      in_string = true;
    } else if (kind == open) {
      if (++depth > limit) return true;
    } else if (kind == close && depth > 0) {
      --depth;
    }
  }
  return false;
}

// Parses `text`; throws json_too_deep beyond `max_depth`, nlohmann::json::parse_error for bad
// syntax (its what() has the byte offset).
inline nlohmann::json parse_json(std::string_view text, std::size_t max_depth = json_max_depth) {
  if (json_nests_deeper_than(text, max_depth)) throw json_too_deep(max_depth);
  return nlohmann::json::parse(text);
}

// parse_json() that never throws: a value that is_discarded() for bad syntax or too deep nesting.
inline nlohmann::json parse_json_or_discarded(std::string_view text, std::size_t max_depth = json_max_depth) {
  if (json_nests_deeper_than(text, max_depth)) return nlohmann::json(nlohmann::json::value_t::discarded);
  return nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
}

// A short human description of `value` for an error message: a number, boolean or null as
// written, a string quoted (cut after 40 characters), a container by its kind and size.
inline std::string describe_json(const nlohmann::json& value) {
  switch (value.type()) {
    case nlohmann::json::value_t::array:
      return "an array of " + std::to_string(value.size());
    case nlohmann::json::value_t::object:
      return "an object of " + std::to_string(value.size()) + " fields";
    case nlohmann::json::value_t::string: {
      const auto& s = value.get_ref<const std::string&>();
      if (s.size() <= 40) return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
      return nlohmann::json(s.substr(0, 40)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
             "...";
    }
    default:
      return value.dump();  // a scalar: never recursive
  }
}

}  // namespace marionette::sdk
