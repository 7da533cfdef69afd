#include "sinks/osc.hpp"

#include <bit>
#include <cstring>

namespace marionette::sinks::osc {

namespace {

void put_u32(std::string& out, uint32_t v) {
  const char bytes[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8),
                         static_cast<char>(v)};
  out.append(bytes, 4);
}

// OSC-string: the bytes, a NUL, then NULs up to a multiple of four (always at least one NUL).
void put_padded(std::string& out, std::string_view s) {
  out.append(s.data(), s.size());
  out.append(4 - s.size() % 4, '\0');
}

uint32_t get_u32(std::string_view bytes, std::size_t at) {
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + at);
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}

// Reads an OSC-string at *at; advances *at past its padding.
std::optional<std::string> get_padded(std::string_view bytes, std::size_t& at) {
  const std::size_t end = bytes.find('\0', at);
  if (end == std::string_view::npos) return std::nullopt;
  const std::size_t next = (end / 4 + 1) * 4;
  if (next > bytes.size()) return std::nullopt;
  for (std::size_t i = end; i < next; ++i)
    if (bytes[i] != '\0') return std::nullopt;
  std::string s(bytes.substr(at, end - at));
  at = next;
  return s;
}

bool decode_message(std::string_view bytes, std::vector<message>& out) {
  std::size_t at = 0;
  auto address = get_padded(bytes, at);
  if (!address || address->empty() || address->front() != '/') return false;
  auto tags = get_padded(bytes, at);
  if (!tags || tags->empty() || tags->front() != ',') return false;
  message m{std::move(*address), {}};
  for (std::size_t i = 1; i < tags->size(); ++i) {
    switch ((*tags)[i]) {
      case 'i':
        if (at + 4 > bytes.size()) return false;
        m.arguments.emplace_back(static_cast<int32_t>(get_u32(bytes, at)));
        at += 4;
        break;
      case 'f':
        if (at + 4 > bytes.size()) return false;
        m.arguments.emplace_back(std::bit_cast<float>(get_u32(bytes, at)));
        at += 4;
        break;
      case 's': {
        auto s = get_padded(bytes, at);
        if (!s) return false;
        m.arguments.emplace_back(std::move(*s));
        break;
      }
      default:
        return false;
    }
  }
  if (at != bytes.size()) return false;
  out.push_back(std::move(m));
  return true;
}

constexpr std::string_view bundle_tag{"#bundle\0", 8};

bool decode_any(std::string_view bytes, std::vector<message>& out, int depth) {
  if (bytes.size() % 4 != 0 || depth > 8) return false;
  if (bytes.substr(0, 8) != bundle_tag) return decode_message(bytes, out);
  if (bytes.size() < 16) return false;
  std::size_t at = 16;  // tag and time tag
  while (at < bytes.size()) {
    if (at + 4 > bytes.size()) return false;
    const uint32_t size = get_u32(bytes, at);
    at += 4;
    if (size == 0 || size % 4 != 0 || size > bytes.size() - at) return false;
    if (!decode_any(bytes.substr(at, size), out, depth + 1)) return false;
    at += size;
  }
  return true;
}

}  // namespace

message_writer::message_writer(std::string& out, std::string_view address, std::string_view type_tags)
    : out_(out) {
  put_padded(out_, address);
  // The type tag string: ',' then the tags, padded like any OSC-string.
  out_.push_back(',');
  out_.append(type_tags.data(), type_tags.size());
  out_.append(4 - (type_tags.size() + 1) % 4, '\0');
}

message_writer& message_writer::add(int32_t value) {
  put_u32(out_, static_cast<uint32_t>(value));
  return *this;
}

message_writer& message_writer::add(float value) {
  put_u32(out_, std::bit_cast<uint32_t>(value));
  return *this;
}

message_writer& message_writer::add(std::string_view value) {
  put_padded(out_, value);
  return *this;
}

bundle_writer::bundle_writer(std::string& out, uint64_t time_tag) : out_(out) {
  out_.append(bundle_tag.data(), bundle_tag.size());
  put_u32(out_, static_cast<uint32_t>(time_tag >> 32));
  put_u32(out_, static_cast<uint32_t>(time_tag));
}

void bundle_writer::close_element() {
  if (size_at_ == std::string::npos) return;
  const uint32_t size = static_cast<uint32_t>(out_.size() - size_at_ - 4);
  for (int i = 0; i < 4; ++i) out_[size_at_ + i] = static_cast<char>(size >> (24 - 8 * i));
  size_at_ = std::string::npos;
}

message_writer bundle_writer::message(std::string_view address, std::string_view type_tags) {
  close_element();
  size_at_ = out_.size();
  out_.append(4, '\0');
  return message_writer(out_, address, type_tags);
}

void bundle_writer::finish() { close_element(); }

std::optional<std::vector<message>> decode_packet(std::string_view bytes) {
  std::vector<message> out;
  if (bytes.empty() || !decode_any(bytes, out, 0)) return std::nullopt;
  return out;
}

}  // namespace marionette::sinks::osc
