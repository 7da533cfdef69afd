#include "sensor/simulate.hpp"

#include "sensor/calibration_trajectory.hpp"
#include "sensor/gesture_trajectory.hpp"
#include "sensor/replay_source.hpp"
#include "sensor/sample_writer.hpp"
#include "sensor/source_stage.hpp"
#include "sensor/synthetic_imu.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

namespace marionette::sensor {
namespace {

namespace asio = boost::asio;
using clock = std::chrono::steady_clock;

// Where samples go: one TCP stream, or one datagram per sample (plus the csv header first).
class sample_link {
 public:
  sample_link(const std::string& connect, const std::string& udp) : tcp_(io_), udp_(io_) {
    if (!connect.empty()) {
      const host_port hp = host_port::parse(connect, "--connect");
      asio::ip::tcp::resolver resolver(io_);
      asio::connect(tcp_, resolver.resolve(hp.host, std::to_string(hp.port)));
      tcp_.set_option(asio::ip::tcp::no_delay(true));
    } else {
      const host_port hp = host_port::parse(udp, "--udp");
      asio::ip::udp::resolver resolver(io_);
      target_ = resolver.resolve(hp.host, std::to_string(hp.port)).begin()->endpoint();
      udp_.open(target_.protocol());
    }
  }
  void send(const std::string& bytes) {
    if (tcp_.is_open())
      asio::write(tcp_, asio::buffer(bytes));
    else
      udp_.send_to(asio::buffer(bytes), target_);
  }
  bool stream() const { return tcp_.is_open(); }

 private:
  asio::io_context io_;
  asio::ip::tcp::socket tcp_;
  asio::ip::udp::socket udp_;
  asio::ip::udp::endpoint target_;
};

// Hands out samples in order: a recording (shifted on each loop) or a script at a fixed rate.
using sample_source = std::function<std::optional<mar_imu_sample>()>;

sample_source recording_source(std::vector<mar_imu_sample> samples, bool loop) {
  auto state = std::make_shared<std::pair<std::vector<mar_imu_sample>, std::size_t>>(std::move(samples), 0);
  const double span = state->first.empty() ? 0.0 : state->first.back().t - state->first.front().t;
  const double step = state->first.size() >= 2 ? span / static_cast<double>(state->first.size() - 1) : 0.01;
  return [state, loop, span, step]() -> std::optional<mar_imu_sample> {
    auto& [all, next] = *state;
    if (all.empty()) return std::nullopt;
    const std::size_t pass = next / all.size();
    if (pass > 0 && !loop) return std::nullopt;
    mar_imu_sample s = all[next % all.size()];
    s.t += static_cast<double>(pass) * (span + step);
    s.seq += pass * (all.back().seq + 1);  // later passes continue the numbering
    ++next;
    return s;
  };
}

// A script's motion over one cycle, whichever kind of script it is.
struct scripted_motion {
  std::function<motion_state(double)> at;
  double cycle;
};

scripted_motion script_motion(const std::string& name) {
  const auto& gestures = gesture_trajectory::scripts();
  if (std::find(gestures.begin(), gestures.end(), name) != gestures.end()) {
    auto trajectory = std::make_shared<gesture_trajectory>(name);
    return {[trajectory](double t) { return trajectory->at(t); }, trajectory->duration()};
  }
  const auto& calibrations = calibration_trajectory::scripts();
  if (std::find(calibrations.begin(), calibrations.end(), name) != calibrations.end()) {
    auto trajectory = std::make_shared<calibration_trajectory>(name);
    return {[trajectory](double t) { return trajectory->at(t); }, trajectory->duration()};
  }
  std::string expected;
  const auto& all = simulate_scripts();
  for (std::size_t i = 0; i < all.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == all.size() ? " or " : ", ") + all[i];
  throw std::invalid_argument("unknown script \"" + name + "\" (expected " + expected + ")");
}

sample_source script_source(const std::string& name, const synthetic_imu_settings& sensor, double rate,
                            bool loop, double duration) {
  const scripted_motion motion = script_motion(name);
  auto imu = std::make_shared<synthetic_imu>(sensor);
  auto next = std::make_shared<uint64_t>(0);
  const bool endless = loop || duration > 0;
  return [=]() -> std::optional<mar_imu_sample> {
    const double t = static_cast<double>(*next) / rate;
    if (!endless && t >= motion.cycle) return std::nullopt;
    const uint64_t seq = (*next)++;
    return imu->read(motion.at(t), t, seq);
  };
}

// `count` finite numbers separated by commas (spaces around them allowed).
std::vector<double> parse_number_list(const std::string& text, std::size_t count, const char* option,
                                      const char* layout) {
  const auto malformed = [&] {
    return std::invalid_argument(std::string(option) + ": expected " + std::to_string(count) +
                                 " comma-separated numbers " + layout + ", got \"" + text + "\"");
  };
  std::vector<double> values;
  std::size_t begin = 0;
  while (true) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    std::size_t a = begin, b = end;
    while (a < b && text[a] == ' ') ++a;
    while (b > a && text[b - 1] == ' ') --b;
    if (a + 1 < b && text[a] == '+' && text[a + 1] != '-') ++a;  // from_chars takes no '+'
    double x = 0.0;
    const auto [ptr, ec] = std::from_chars(text.data() + a, text.data() + b, x);
    if (a == b || ec != std::errc() || ptr != text.data() + b || !std::isfinite(x)) throw malformed();
    values.push_back(x);
    if (end == text.size()) break;
    begin = end + 1;
  }
  if (values.size() != count) throw malformed();
  return values;
}

Eigen::Vector3d parse_vector(const std::string& text, const char* option) {
  const std::vector<double> v = parse_number_list(text, 3, option, "X,Y,Z");
  return {v[0], v[1], v[2]};
}

}  // namespace

const std::vector<std::string>& simulate_scripts() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> all = gesture_trajectory::scripts();
    for (const std::string& name : calibration_trajectory::scripts()) all.push_back(name);
    return all;
  }();
  return names;
}

synthetic_imu_settings simulated_sensor(const simulate_options& o) {
  synthetic_imu_settings s;
  if (!o.mag_offset.empty()) s.mag_offset = parse_vector(o.mag_offset, "--mag-offset");
  if (!o.mag_matrix.empty()) {
    const std::vector<double> m =
        parse_number_list(o.mag_matrix, 9, "--mag-matrix", "a,b,c,d,e,f,g,h,i (row-major)");
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s.mag_matrix(i, j) = m[3 * i + j];
    if (!(std::abs(s.mag_matrix.determinant()) > 1e-9))
      throw std::invalid_argument("--mag-matrix: the matrix must be invertible, got \"" + o.mag_matrix +
                                  "\"");
  }
  if (!o.accel_offset.empty()) s.accel_bias = parse_vector(o.accel_offset, "--accel-offset");
  if (!o.accel_scale.empty()) {
    s.accel_scale = parse_vector(o.accel_scale, "--accel-scale");
    if (!(s.accel_scale.minCoeff() > 0.0))
      throw std::invalid_argument("--accel-scale: every scale must be > 0, got \"" + o.accel_scale + "\"");
  }
  if (!o.gyro_bias.empty()) s.gyro_bias = parse_vector(o.gyro_bias, "--gyro-bias");
  return s;
}

namespace {

// The first distortion option given, for refusing them with a recording.
const char* distortion_given(const simulate_options& o) {
  if (!o.mag_offset.empty()) return "--mag-offset";
  if (!o.mag_matrix.empty()) return "--mag-matrix";
  if (!o.accel_offset.empty()) return "--accel-offset";
  if (!o.accel_scale.empty()) return "--accel-scale";
  if (!o.gyro_bias.empty()) return "--gyro-bias";
  return nullptr;
}

}  // namespace

int run_simulate(const simulate_options& o, std::ostream& out, std::ostream& err) {
  if (o.connect.empty() == o.udp.empty()) {
    err << "simulate: give exactly one of --connect HOST:PORT or --udp HOST:PORT\n";
    return 2;
  }
  if (o.replay.empty() == o.script.empty()) {
    err << "simulate: give exactly one of --replay FILE or --script NAME\n";
    return 2;
  }
  if (!(o.rate > 0.0) || !std::isfinite(o.rate)) {
    err << "simulate: --rate must be a number of samples per second > 0\n";
    return 2;
  }
  if (!(o.speed > 0.0) || !std::isfinite(o.speed)) {
    err << "simulate: --speed must be a number > 0 (1 = real time)\n";
    return 2;
  }
  if (!(o.duration >= 0.0)) {
    err << "simulate: --duration must be >= 0\n";
    return 2;
  }
  wire_format format;
  sample_source source;
  try {
    format = parse_wire_format(o.format);
    host_port::parse(o.connect.empty() ? o.udp : o.connect, o.connect.empty() ? "--udp" : "--connect");
    if (!o.replay.empty()) {
      if (const char* option = distortion_given(o))
        throw std::invalid_argument(std::string(option) + " applies to a --script, not to a --replay");
      parser_settings settings;
      settings.max_line = 65536;
      source = recording_source(read_samples(o.replay, "auto", settings), o.loop || o.duration > 0);
    } else {
      source = script_source(o.script, simulated_sensor(o), o.rate, o.loop, o.duration);
    }
  } catch (const std::exception& e) {
    err << "simulate: " << e.what() << "\n";
    return 2;
  }

  uint64_t sent = 0;
  try {
    sample_link link(o.connect, o.udp);
    std::string bytes;
    if (format == wire_format::csv) bytes = csv_record_header();
    if (!link.stream() && !bytes.empty()) link.send(bytes), bytes.clear();
    const clock::time_point begin = clock::now();
    std::optional<double> first_t;
    while (auto sample = source()) {
      if (!first_t) first_t = sample->t;
      const double offset = sample->t - *first_t;
      if (o.duration > 0 && offset >= o.duration) break;
      std::this_thread::sleep_until(begin + std::chrono::duration_cast<clock::duration>(
                                                std::chrono::duration<double>(offset / o.speed)));
      if (!link.stream() && format == wire_format::csv && sent > 0 && sent % 100 == 0)
        bytes = csv_record_header();  // a lost first datagram must not lose the layout for good
      append_sample(format, *sample, bytes);
      link.send(bytes);
      bytes.clear();
      ++sent;
    }
  } catch (const std::exception& e) {
    err << "simulate: " << e.what() << " after " << sent << " samples\n";
    return 1;
  }
  out << "sent " << sent << " samples (" << to_string(format) << ") to "
      << (o.connect.empty() ? o.udp : o.connect) << "\n";
  return 0;
}

}  // namespace marionette::sensor
