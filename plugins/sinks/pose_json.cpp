#include "sinks/pose_json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <nlohmann/json.hpp>

namespace marionette::sinks {

namespace {

void put_number(std::string& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{}", v);
  else
    out += "null";
}

void put_short(std::string& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{:.6g}", v);
  else
    out += "null";
}

void put_vec3(std::string& out, const double v[3]) {
  out += '[';
  put_short(out, v[0]);
  out += ',';
  put_short(out, v[1]);
  out += ',';
  put_short(out, v[2]);
  out += ']';
}

void put_string(std::string& out, const char* s) {
  if (s == nullptr) {
    out += "null";
    return;
  }
  out += nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void put_field(std::string& out, std::string_view key, double v) {
  out += ",\"";
  out += key;
  out += "\":";
  put_number(out, v);
}

}  // namespace

std::string_view gesture_event_name(mar_gesture_kind kind) {
  switch (kind) {
    case MAR_GESTURE_START:
      return "start";
    case MAR_GESTURE_END:
      return "end";
    case MAR_GESTURE_PARTIAL:
      return "partial";
    case MAR_GESTURE_RECOGNIZED:
      return "recognized";
    case MAR_GESTURE_REJECTED:
      return "rejected";
  }
  return "unknown";
}

void encode_pose_json(const mar_pose_frame& f, std::string& out) {
  fmt::format_to(std::back_inserter(out), R"({{"type":"pose","seq":{},"t":)", f.seq);
  put_number(out, f.t);
  out += R"(,"root":)";
  put_vec3(out, f.root);
  out += R"(,"q":{)";
  const uint32_t n = f.skeleton ? std::min(f.bone_count, f.skeleton->bone_count) : 0;
  for (uint32_t i = 0; i < n; ++i) {
    if (i) out += ',';
    put_string(out, f.skeleton->bones[i].name ? f.skeleton->bones[i].name : "");
    out += ":[";
    const double* q = f.rotations[i];  // w x y z inside; x y z w on the wire
    put_short(out, q[1]);
    out += ',';
    put_short(out, q[2]);
    out += ',';
    put_short(out, q[3]);
    out += ',';
    put_short(out, q[0]);
    out += ']';
  }
  out += "}}";
}

void encode_gesture_json(const mar_gesture_event& e, std::string& out) {
  fmt::format_to(std::back_inserter(out), R"({{"type":"gesture","event":"{}","t":)",
                 gesture_event_name(e.kind));
  put_number(out, e.t);
  out += R"(,"name":)";
  put_string(out, e.name);
  put_field(out, "distance", e.distance);
  put_field(out, "threshold", e.threshold);
  put_field(out, "start_t", e.start_t);
  put_field(out, "end_t", e.end_t);
  if (e.kind == MAR_GESTURE_PARTIAL) put_field(out, "progress", e.progress);
  out += R"(,"features":{"speed":)";
  put_number(out, e.speed);
  put_field(out, "duration", e.duration);
  put_field(out, "amplitude", e.amplitude);
  out += R"(,"orientation":)";
  put_vec3(out, e.orientation);
  fmt::format_to(std::back_inserter(out), R"(}},"sub_segments":{},"candidates":[)", e.sub_segments);
  for (uint32_t i = 0; i < e.candidate_count && e.candidates; ++i) {
    if (i) out += ',';
    out += R"({"name":)";
    put_string(out, e.candidates[i].name);
    put_field(out, "distance", e.candidates[i].distance);
    put_field(out, "threshold", e.candidates[i].threshold);
    out += '}';
  }
  out += "]}";
}

}  // namespace marionette::sinks
