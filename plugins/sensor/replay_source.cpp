#include "sensor/replay_source.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <stdexcept>

namespace marionette::sensor {
namespace {

std::string pick_format(const std::filesystem::path& file, const std::string& format) {
  if (format != "auto") return format;
  const std::string ext = file.extension().string();
  if (ext == ".json" || ext == ".jsonl" || ext == ".ndjson") return "json";
  if (ext == ".bin") return "binary";
  return "csv";
}

// Collects samples; forwards drops to another receiver when given (the stage's counters).
class collector final : public sample_receiver {
 public:
  collector(std::vector<mar_imu_sample>& samples, sample_receiver* drops)
      : samples_(samples), drops_(drops) {}
  void on_sample(const mar_imu_sample& s) override { samples_.push_back(s); }
  void on_drop(drop_reason r) override {
    if (drops_) drops_->on_drop(r);
  }
  void on_sequence_gap(uint64_t missing) override {
    if (drops_) drops_->on_sequence_gap(missing);
  }
  void on_garbage(uint64_t bytes) override {
    if (drops_) drops_->on_garbage(bytes);
  }
  void on_resync() override {
    if (drops_) drops_->on_resync();
  }

 private:
  std::vector<mar_imu_sample>& samples_;
  sample_receiver* drops_;
};

}  // namespace

std::vector<mar_imu_sample> read_samples(const std::filesystem::path& file, const std::string& format,
                                         const parser_settings& settings, sample_receiver* drops) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  parser_settings file_settings = settings;
  file_settings.headers_split_streams = true;  // a recording may be spliced from several
  const auto parser = make_parser(parse_wire_format(pick_format(file, format)), file_settings);
  std::vector<mar_imu_sample> samples;
  collector sink(samples, drops);
  std::vector<char> chunk(1 << 16);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n > 0) parser->feed(std::string_view(chunk.data(), n), 0.0, sink);
  }
  if (in.bad()) throw std::runtime_error("cannot read " + file.string());
  parser->finish(0.0, sink);
  return samples;
}

replay_rate replay_rate::from_json(const nlohmann::json& value) {
  replay_rate r;
  if (value.is_string() && value == "realtime") return r;
  if (value.is_string() && value == "max") {
    r.max = true;
    return r;
  }
  if (value.is_number() && value.get<double>() > 0.0) {
    r.factor = value.get<double>();
    return r;
  }
  throw sdk::bad_params("rate: expected \"realtime\", \"max\" or a speed factor > 0");
}

namespace {
// The replay's format may be "auto", which the common settings do not know.
nlohmann::json common_params(nlohmann::json params) {
  if (params.is_object() && params.value("format", std::string("auto")) == "auto") params["format"] = "csv";
  return params;
}
}  // namespace

replay_source::replay_source(sdk::host_ref host, const nlohmann::json& params)
    : source_stage(host, common_params(params)),
      file_(params.value("file", std::string())),
      format_(params.value("format", std::string("auto"))),
      loop_(params.value("loop", false)),
      rate_(replay_rate::from_json(params.value("rate", nlohmann::json("realtime")))) {
  if (file_.empty()) throw sdk::bad_params("file: must name a recording");
  if (file_.is_relative() && !std::filesystem::exists(file_) && !host.data_dir().empty() &&
      std::filesystem::exists(std::filesystem::path(host.data_dir()) / file_))
    file_ = std::filesystem::path(host.data_dir()) / file_;
  if (!std::filesystem::is_regular_file(file_))
    throw sdk::bad_params("file: " + file_.string() + " is not a readable file");
}

replay_source::~replay_source() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void replay_source::start() {
  source_stage::start();
  samples_ = read_samples(file_, format_, settings().parser, this);
  spliced_ = std::any_of(samples_.begin(), samples_.end(),
                         [](const mar_imu_sample& s) { return (s.flags & MAR_IMU_OTHER_SENSOR) != 0; });
  host().info("replaying " + std::to_string(samples_.size()) + " samples from " + file_.string());
  {
    std::lock_guard lock(mutex_);
    stopping_ = false;
    finished_ = false;
  }
  thread_ = std::thread([this] { run(); });
}

void replay_source::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  source_stage::stop();
}

bool replay_source::finished() const {
  std::lock_guard lock(mutex_);
  return finished_;
}

bool replay_source::wait_until(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock lock(mutex_);
  wake_.wait_until(lock, deadline, [this] { return stopping_; });
  return !stopping_;
}

bool replay_source::emit_retrying(const mar_imu_sample& sample) {
  recording().write(sample);
  while (host().emit(sample) == MAR_DROPPED) {
    if (!wait_until(std::chrono::steady_clock::now() + std::chrono::milliseconds(1))) return false;
  }
  return true;
}

void replay_source::run() {
  using clock = std::chrono::steady_clock;
  set_connected(!samples_.empty());
  double offset = 0.0;  // added to the file's t on each pass after the first
  const double span = samples_.empty() ? 0.0 : samples_.back().t - samples_.front().t;
  const double step = samples_.size() >= 2 ? span / static_cast<double>(samples_.size() - 1) : 0.01;
  const clock::time_point begin = clock::now();
  const double first_t = samples_.empty() ? 0.0 : samples_.front().t;
  bool first_pass = true;
  do {
    bool pass_start = true;
    for (mar_imu_sample sample : samples_) {
      sample.t += offset;
      // The next pass jumps from the file's end to its start: not a motion of the hand. In a file
      // spliced from several sensors' recordings, the end and the start may be different ones.
      if (pass_start && !first_pass)
        sample.flags |= MAR_IMU_DISCONTINUITY | (spliced_ ? MAR_IMU_OTHER_SENSOR : 0u);
      pass_start = false;
      if (!rate_.max && !(sample.flags & MAR_IMU_HOST_TIME)) {
        const auto due = begin + std::chrono::duration_cast<clock::duration>(
                                     std::chrono::duration<double>((sample.t - first_t) / rate_.factor));
        if (!wait_until(due)) return;
      } else {
        std::lock_guard lock(mutex_);
        if (stopping_) return;
      }
      sample.host_t = host().now();
      if (sample.flags & MAR_IMU_HOST_TIME) sample.t = sample.host_t;
      if (!emit_retrying(sample)) return;
    }
    offset += span + step;
    first_pass = false;
  } while (loop_ && !samples_.empty());
  set_connected(false);
  host().info("replay of " + file_.string() + " finished");
  std::lock_guard lock(mutex_);
  finished_ = true;
}

}  // namespace marionette::sensor
