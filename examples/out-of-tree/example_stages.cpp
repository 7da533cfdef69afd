// Two stages of a third-party module, written with the C++ SDK (<marionette/sdk.hpp>):
//   org.example.smooth  an exponential low-pass on the gravity-free acceleration of motion samples;
//   org.example.csvlog  a line of gestures.csv (in its data folder) per recognized or rejected gesture.
// Third-party stage ids start with the vendor's reverse domain name.
#include <marionette/sdk.hpp>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace {

namespace fs = std::filesystem;
namespace sdk = marionette::sdk;
using nlohmann::json;

// y += alpha * (x - y) on linear_accel and linear_accel_body; everything else passes unchanged.
// One sample out per sample in.
class smooth final : public sdk::stage {
 public:
  // clang-format off
  static constexpr sdk::stage_info info{
      "org.example.smooth",
      MAR_KIND_FUSION,
      "1.0.0",
      "low-pass on the linear acceleration of motion samples",
      R"({"type": "object", "additionalProperties": false, "properties": {
          "alpha": {"type": "number", "exclusiveMinimum": 0, "maximum": 1, "default": 0.5,
                    "description": "weight of each new sample; 1 passes samples through"}}})",
      MAR_MASK(MAR_MSG_MOTION),
      MAR_MASK(MAR_MSG_MOTION)};
  // clang-format on

  smooth(sdk::host_ref host, const json& params) : stage(host), alpha_(params["alpha"].get<double>()) {}

  mar_status process(const mar_message& m) override {
    if (m.type != MAR_MSG_MOTION) return MAR_OK;
    mar_motion_sample s = *m.as.motion;
    // The first sample, a source that starts over (its time goes back) or a new stream (the
    // discontinuity flag, ABI 1.2) starts the filter.
    const bool restart = !primed_ || s.t < last_t_ || (s.flags & MAR_MOTION_DISCONTINUITY);
    primed_ = true;
    last_t_ = s.t;
    const auto filter = [&](double(&state)[3], double(&value)[3]) {
      for (int i = 0; i < 3; ++i) {
        state[i] = restart ? value[i] : state[i] + alpha_ * (value[i] - state[i]);
        value[i] = state[i];
      }
    };
    filter(world_, s.linear_accel);
    filter(body_, s.linear_accel_body);
    return host().emit(s);
  }

 private:
  double alpha_;
  bool primed_ = false;
  double last_t_ = 0;
  double world_[3] = {};
  double body_[3] = {};
};

// Appends t,event,name,distance,threshold,start_t,end_t,duration,speed,amplitude for each
// recognized or rejected gesture (unknown values empty) and counts the lines in "written".
class csvlog final : public sdk::stage {
 public:
  static constexpr sdk::stage_info info{
      "org.example.csvlog",
      MAR_KIND_SINK,
      "1.0.0",
      "appends recognized and rejected gestures to gestures.csv in its data folder",
      R"({"type": "object", "additionalProperties": false})",
      MAR_MASK(MAR_MSG_GESTURE),
      0};

  csvlog(sdk::host_ref host, const json&) : stage(host) {
    if (host.data_dir().empty()) throw sdk::bad_params("the host offers no data folder for gestures.csv");
    path_ = fs::path(host.data_dir()) / "gestures.csv";
    host.declare("written");
  }

  void start() override {
    std::error_code ec;
    const auto size = fs::file_size(path_, ec);
    out_.open(path_, std::ios::app);
    if (!out_) throw std::runtime_error("cannot open " + path_.string() + ": " + std::strerror(errno));
    if (ec || size == 0) write("t,event,name,distance,threshold,start_t,end_t,duration,speed,amplitude\n");
  }
  void stop() override { out_.close(); }

  mar_status process(const mar_message& m) override {
    if (m.type != MAR_MSG_GESTURE) return MAR_OK;
    const mar_gesture_event& e = *m.as.gesture;
    if (e.kind != MAR_GESTURE_RECOGNIZED && e.kind != MAR_GESTURE_REJECTED) return MAR_OK;
    std::string line;
    put_number(line, e.t);
    line += e.kind == MAR_GESTURE_RECOGNIZED ? ",recognized," : ",rejected,";
    put_text(line, e.name ? e.name : "");
    for (double value : {e.distance, e.threshold, e.start_t, e.end_t, e.duration, e.speed, e.amplitude}) {
      line += ',';
      put_number(line, value);
    }
    line += '\n';
    write(line);
    host().count("written");
    return MAR_OK;
  }

 private:
  // Shortest text that reads back as the same double; NaN (unknown) is an empty field.
  static void put_number(std::string& line, double value) {
    if (std::isnan(value)) return;
    char buffer[32];
    const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
    line.append(buffer, end);
  }
  // Class names are the user's: quoted (RFC 4180) when they hold a comma, a quote or a line break.
  static void put_text(std::string& line, std::string_view text) {
    if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
      line += text;
      return;
    }
    line += '"';
    for (char c : text) {
      if (c == '"') line += '"';
      line += c;
    }
    line += '"';
  }
  // Flushed line by line: the file is whole up to the last event even if the daemon dies.
  void write(const std::string& text) {
    out_ << text;
    out_.flush();
    if (!out_) throw std::runtime_error("cannot write " + path_.string());
  }

  fs::path path_;
  std::ofstream out_;
};

}  // namespace

MARIONETTE_DEFINE_PLUGIN(example_stages_entry, "org.example.stages", "1.0.0", smooth, csvlog)
MARIONETTE_EXPORT_PLUGIN(example_stages_entry)
