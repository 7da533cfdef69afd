#include "sensor/binary_codec.hpp"

#include "sensor/crc16.hpp"

#include <bit>
#include <cmath>
#include <cstring>

namespace marionette::sensor {
namespace {

static_assert(std::endian::native == std::endian::little, "the binary codec assumes a little-endian host");

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <class T>
T get(const uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

constexpr std::size_t slice = 1024;  // input is scanned in slices of this size to bound the buffer

}  // namespace

void encode_binary_frame(const mar_imu_sample& s, std::string& out, bool host_time) {
  const std::size_t start = out.size();
  out.push_back(static_cast<char>(binary_sync0));
  out.push_back(static_cast<char>(binary_sync1));
  out.push_back(static_cast<char>(binary_type_imu));
  out.push_back(static_cast<char>(binary_imu_payload_size));
  put<uint32_t>(out, static_cast<uint32_t>(s.seq));
  put<uint64_t>(out, host_time ? binary_no_time : static_cast<uint64_t>(std::llround(s.t * 1e6)));
  for (double v : s.gyro) put<float>(out, static_cast<float>(v));
  for (double v : s.accel) put<float>(out, static_cast<float>(v));
  for (double v : s.mag) put<float>(out, static_cast<float>(v));
  put<float>(out, static_cast<float>(s.temperature));
  put<uint32_t>(out, s.buttons);
  const auto* bytes = reinterpret_cast<const uint8_t*>(out.data()) + start;
  put<uint16_t>(out, crc16_ccitt(bytes + 2, binary_header_size - 2 + binary_imu_payload_size));
}

binary_parser::binary_parser(const parser_settings& settings) : sample_parser(settings) {
  buffer_.reserve(slice + binary_max_frame);
}

void binary_parser::feed(std::string_view bytes, double host_t, sample_receiver& out) {
  while (!bytes.empty()) {
    const std::size_t n = bytes.size() < slice ? bytes.size() : slice;
    buffer_.append(bytes.data(), n);
    bytes.remove_prefix(n);
    scan(host_t, out);
  }
}

// A partial frame at the end of the stream is garbage.
void binary_parser::finish(double, sample_receiver& out) {
  if (!buffer_.empty()) out.on_garbage(buffer_.size());
  buffer_.clear();
}

void binary_parser::reset() {
  sample_parser::reset();
  buffer_.clear();
}

void binary_parser::scan(double host_t, sample_receiver& out) {
  const auto* data = reinterpret_cast<const uint8_t*>(buffer_.data());
  const std::size_t size = buffer_.size();
  std::size_t pos = 0;
  uint64_t garbage = 0;
  while (pos < size) {
    // Step 1: find the sync word (a lone 0xA5 at the very end may be its first half).
    if (data[pos] != binary_sync0 || (pos + 1 < size && data[pos + 1] != binary_sync1)) {
      ++pos;
      ++garbage;
      continue;
    }
    // Step 2: wait for the whole frame its length announces.
    if (size - pos < binary_header_size) break;
    const std::size_t payload = data[pos + 3];
    const std::size_t frame = binary_header_size + payload + 2;
    if (size - pos < frame) break;
    // Step 3: check the CRC; on a mismatch this sync word was not a frame's, look one byte on.
    const uint16_t crc = get<uint16_t>(data + pos + binary_header_size + payload);
    if (crc16_ccitt(data + pos + 2, binary_header_size - 2 + payload) != crc) {
      out.on_drop(drop_reason::bad_crc);
      ++pos;
      ++garbage;
      continue;
    }
    if (garbage > 0) out.on_garbage(garbage);
    garbage = 0;
    decode_frame(data + pos, payload, host_t, out);
    pos += frame;
  }
  if (garbage > 0) out.on_garbage(garbage);
  buffer_.erase(0, pos);
}

// Step 4: a frame with a valid CRC becomes a sample (type 1) or is skipped (other types).
void binary_parser::decode_frame(const uint8_t* frame, std::size_t payload_size, double host_t,
                                 sample_receiver& out) {
  if (frame[2] != binary_type_imu) return out.on_drop(drop_reason::unknown_type);
  if (payload_size != binary_imu_payload_size) return out.on_drop(drop_reason::malformed);
  const uint8_t* p = frame + binary_header_size;
  raw_sample raw;
  mar_imu_sample& s = raw.imu;
  s.seq = get<uint32_t>(frame + 4);
  raw.has_seq = true;
  const uint64_t t_us = get<uint64_t>(p);
  // Beyond 2^53 us (285 years) a time no longer survives the trip through a double.
  if (t_us != binary_no_time && t_us > (uint64_t{1} << 53)) return out.on_drop(drop_reason::malformed);
  raw.has_time = t_us != binary_no_time;
  s.t = raw.has_time ? static_cast<double>(t_us) * 1e-6 : 0.0;
  for (int i = 0; i < 3; ++i) s.gyro[i] = get<float>(p + 8 + 4 * i);
  for (int i = 0; i < 3; ++i) s.accel[i] = get<float>(p + 20 + 4 * i);
  for (int i = 0; i < 3; ++i) s.mag[i] = get<float>(p + 32 + 4 * i);
  s.temperature = get<float>(p + 44);
  s.buttons = get<uint32_t>(p + 48);
  deliver(raw, host_t, out);
}

}  // namespace marionette::sensor
