// Splits a byte stream into lines with a bounded buffer, for the text formats (csv, json).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace marionette::sensor {

// Collects bytes until '\n' (a trailing '\r' is removed) and calls on_line(line) for each line,
// or on_overlong() once for a line longer than max_line, whose rest is then skipped up to its
// newline. Memory never exceeds max_line bytes, whatever the input. Not thread-safe.
class line_splitter {
 public:
  explicit line_splitter(std::size_t max_line) : max_line_(max_line) {
    buffer_.reserve(max_line < 4096 ? max_line : 4096);
  }

  template <class OnLine, class OnOverlong>
  void feed(std::string_view bytes, OnLine&& on_line, OnOverlong&& on_overlong) {
    while (!bytes.empty()) {
      const std::size_t nl = bytes.find('\n');
      const std::string_view part = bytes.substr(0, nl);
      if (skipping_) {
        // Inside an overlong line: drop everything up to its end.
      } else if (buffer_.empty() && nl != std::string_view::npos && part.size() <= max_line_ + 1) {
        emit(part, on_line, on_overlong);                         // fast path: a whole line inside this chunk
      } else if (buffer_.size() + part.size() > max_line_ + 1) {  // +1 leaves room for a '\r'
        buffer_.clear();
        skipping_ = true;
        on_overlong();
      } else {
        buffer_.append(part);
        if (nl != std::string_view::npos) {
          emit(buffer_, on_line, on_overlong);
          buffer_.clear();
        }
      }
      if (nl == std::string_view::npos) return;
      skipping_ = false;
      bytes.remove_prefix(nl + 1);
    }
  }

  // End of stream: a pending line without a newline is delivered.
  template <class OnLine, class OnOverlong>
  void finish(OnLine&& on_line, OnOverlong&& on_overlong) {
    if (!skipping_ && !buffer_.empty()) emit(buffer_, on_line, on_overlong);
    buffer_.clear();
    skipping_ = false;
  }

  void reset() {
    buffer_.clear();
    skipping_ = false;
  }

  std::size_t buffered() const { return buffer_.size(); }

 private:
  template <class OnLine, class OnOverlong>
  void emit(std::string_view line, OnLine& on_line, OnOverlong& on_overlong) {
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > max_line_) return on_overlong();
    on_line(line);
  }

  std::size_t max_line_;
  std::string buffer_;
  bool skipping_ = false;
};

}  // namespace marionette::sensor
