#include "sinks/stream_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

namespace marionette::sinks {

namespace {

void put_exact(std::string& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{}", v);
  else
    out += "null";
}

void put_exact_vec3(std::string& out, const char* key, const double v[3]) {
  out += ",\"";
  out += key;
  out += "\":[";
  put_exact(out, v[0]);
  out += ',';
  put_exact(out, v[1]);
  out += ',';
  put_exact(out, v[2]);
  out += ']';
}

}  // namespace

void encode_imu_line(const mar_imu_sample& s, std::string& out) {
  out += R"({"type":"imu","t":)";
  put_exact(out, s.t);
  fmt::format_to(std::back_inserter(out), R"(,"seq":{})", s.seq);
  put_exact_vec3(out, "gyro", s.gyro);
  put_exact_vec3(out, "accel", s.accel);
  put_exact_vec3(out, "mag", s.mag);
  out += R"(,"temperature":)";
  put_exact(out, s.temperature);
  fmt::format_to(std::back_inserter(out), R"(,"buttons":{}}})", s.buttons);
}

void encode_motion_line(const mar_motion_sample& m, std::string& out) {
  out += R"({"type":"motion","t":)";
  put_exact(out, m.t);
  out += R"(,"q":[)";  // x y z w, like poses
  for (int k : {1, 2, 3, 0}) {
    put_exact(out, m.q[k]);
    out += k == 0 ? ']' : ',';
  }
  put_exact_vec3(out, "euler", m.euler);
  put_exact_vec3(out, "linear_accel", m.linear_accel);
  put_exact_vec3(out, "gyro", m.imu.gyro);
  put_exact_vec3(out, "accel", m.imu.accel);
  put_exact_vec3(out, "gyro_bias", m.gyro_bias);
  fmt::format_to(std::back_inserter(out), R"(,"buttons":{},"rest":{},"mag_disturbed":{}}})", m.imu.buttons,
                 (m.flags & MAR_MOTION_REST) ? "true" : "false",
                 (m.flags & MAR_MOTION_MAG_DISTURBED) ? "true" : "false");
}

}  // namespace marionette::sinks
