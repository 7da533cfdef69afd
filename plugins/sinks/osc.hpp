// A small OSC 1.0 encoder and decoder: messages with int32, float32 and string arguments, and
// bundles of messages. Big-endian, every field padded to a multiple of four bytes, as the OSC 1.0
// specification says. Used by sink.vmc to send and by its tests to read back what was sent.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace marionette::sinks::osc {

// Appends one OSC message to a byte buffer: address, type tag string, then arguments in the
// order they are added. Not thread-safe; reuse one writer per sending thread (clear() keeps the
// buffer's capacity, so a steady frame rate allocates nothing).
class message_writer {
 public:
  // Starts a message at the end of out. type_tags excludes the leading ',' (e.g. "sfff").
  message_writer(std::string& out, std::string_view address, std::string_view type_tags);
  message_writer& add(int32_t value);
  message_writer& add(float value);
  message_writer& add(std::string_view value);

 private:
  std::string& out_;
};

// Writes an OSC bundle: "#bundle", a time tag, then elements each preceded by its int32 size.
// Not thread-safe.
class bundle_writer {
 public:
  // The OSC time tag meaning "immediately".
  static constexpr uint64_t immediately = 1;

  explicit bundle_writer(std::string& out, uint64_t time_tag = immediately);
  // Begins an element message; the writer fills in its size when the next element begins or at
  // finish().
  message_writer message(std::string_view address, std::string_view type_tags);
  // Completes the last element's size. Call once, after the last message.
  void finish();

 private:
  void close_element();
  std::string& out_;
  std::size_t size_at_ = std::string::npos;  // offset of the open element's size field
};

// One decoded argument.
using argument = std::variant<int32_t, float, std::string>;

struct message {
  std::string address;
  std::vector<argument> arguments;
};

// A packet is a message or a bundle; a decoded bundle is flattened into its messages (nested
// bundles included, in order). Returns std::nullopt for anything malformed: sizes that do not
// add up, unpadded or unterminated strings, type tags other than i, f, s, or a missing ','.
std::optional<std::vector<message>> decode_packet(std::string_view bytes);

}  // namespace marionette::sinks::osc
