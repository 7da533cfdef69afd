// Parse throughput of the sensor wire formats, in samples per second on one core, each against
// a baseline over the same bytes in the same process (the ratio is the figure to compare across
// machines):
//   csv    vs memchr line splitting + strtod of every field
//   json   vs memchr line splitting + strtod of every number in the line
//   binary vs a CRC-16 pass over every frame
// Input: BROAD trial 02 (real 9-axis data, 53240 samples) as csv, and the same samples written as
// json lines and binary frames.
#include "sensor/binary_codec.hpp"
#include "sensor/crc16.hpp"
#include "sensor/csv_parser.hpp"
#include "sensor/json_parser.hpp"
#include "sensor/replay_source.hpp"
#include "sensor/sample_writer.hpp"

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace marionette::sensor {
namespace {

struct inputs {
  std::string csv, json, binary;
  std::size_t samples = 0;
};

const inputs& data() {
  static const inputs in = [] {
    inputs d;
    const std::string path =
        std::string(MARIONETTE_SHARED_DIR) + "/data/broad/02_undisturbed_slow_rotation_B.csv";
    std::ifstream f(path, std::ios::binary);
    if (!f) {
      std::fprintf(stderr, "cannot read %s\n", path.c_str());
      std::exit(2);
    }
    std::ostringstream text;
    text << f.rdbuf();
    d.csv = text.str();
    const auto samples = read_samples(path, "csv", {});
    d.samples = samples.size();
    for (const auto& s : samples) {
      append_json_line(s, d.json);
      encode_binary_frame(s, d.binary);
    }
    return d;
  }();
  return in;
}

class counting_receiver final : public sample_receiver {
 public:
  void on_sample(const mar_imu_sample& s) override {
    ++samples;
    sum += s.gyro[0];
  }
  void on_drop(drop_reason) override { ++drops; }
  void on_sequence_gap(uint64_t) override {}
  std::size_t samples = 0, drops = 0;
  double sum = 0;
};

// Feeds bytes in 4 KiB chunks, as a socket read would.
template <class Parser>
void run_parser(benchmark::State& state, const std::string& bytes) {
  std::size_t total = 0;
  for (auto _ : state) {
    Parser parser({});
    counting_receiver out;
    for (std::size_t i = 0; i < bytes.size(); i += 4096)
      parser.feed(std::string_view(bytes).substr(i, 4096), 0.0, out);
    parser.finish(0.0, out);
    if (out.samples != data().samples) state.SkipWithError("wrong sample count");
    benchmark::DoNotOptimize(out.sum);
    total += out.samples;
  }
  state.SetItemsProcessed(static_cast<int64_t>(total));
}

// memchr splits lines; strtod reads each number (fields separated by , [ ] : or letters).
void run_strtod_baseline(benchmark::State& state, const std::string& bytes) {
  std::size_t total = 0;
  for (auto _ : state) {
    double sum = 0;
    std::size_t lines = 0;
    const char* p = bytes.data();
    const char* end = p + bytes.size();
    std::string line;
    while (p < end) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      if (nl == nullptr) nl = end;
      line.assign(p, nl);  // NUL-terminated for strtod, as a line buffer would be
      const char* c = line.c_str();
      while (*c) {
        if ((*c >= '0' && *c <= '9') || *c == '-' || *c == '.') {
          char* next = nullptr;
          sum += std::strtod(c, &next);
          c = next > c ? next : c + 1;
        } else {
          ++c;
        }
      }
      ++lines;
      p = nl + 1;
    }
    benchmark::DoNotOptimize(sum);
    total += lines - 1;  // the csv header / one line per sample
  }
  state.SetItemsProcessed(static_cast<int64_t>(total));
}

void run_crc_baseline(benchmark::State& state, const std::string& bytes) {
  const std::size_t frame = binary_header_size + binary_imu_payload_size + 2;
  std::size_t total = 0;
  for (auto _ : state) {
    uint32_t acc = 0;
    const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
    for (std::size_t i = 0; i + frame <= bytes.size(); i += frame) acc += crc16_ccitt(p + i + 2, frame - 4);
    benchmark::DoNotOptimize(acc);
    total += bytes.size() / frame;
  }
  state.SetItemsProcessed(static_cast<int64_t>(total));
}

void csv_baseline(benchmark::State& s) { run_strtod_baseline(s, data().csv); }
void csv_parse(benchmark::State& s) { run_parser<csv_parser>(s, data().csv); }
void json_baseline(benchmark::State& s) { run_strtod_baseline(s, data().json); }
void json_parse(benchmark::State& s) { run_parser<json_parser>(s, data().json); }
void binary_baseline(benchmark::State& s) { run_crc_baseline(s, data().binary); }
void binary_parse(benchmark::State& s) { run_parser<binary_parser>(s, data().binary); }

BENCHMARK(csv_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(csv_parse)->Unit(benchmark::kMillisecond);
BENCHMARK(json_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(json_parse)->Unit(benchmark::kMillisecond);
BENCHMARK(binary_baseline)->Unit(benchmark::kMillisecond);
BENCHMARK(binary_parse)->Unit(benchmark::kMillisecond);

// Prints the usual table, then one line per format: parser samples/s and its ratio to the baseline.
class ratio_reporter final : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const auto it = run.counters.find("items_per_second");
      if (it != run.counters.end()) rates_[run.benchmark_name()] = it->second.value;
    }
  }
  void print_ratios() const {
    for (const char* format : {"csv", "json", "binary"}) {
      const auto parse = rates_.find(std::string(format) + "_parse");
      const auto base = rates_.find(std::string(format) + "_baseline");
      if (parse == rates_.end() || base == rates_.end()) continue;
      std::printf("%-6s %12.0f samples/s per core, %.2fx its baseline (%.0f samples/s)\n", format,
                  parse->second, parse->second / base->second, base->second);
    }
  }

 private:
  std::map<std::string, double> rates_;
};

}  // namespace
}  // namespace marionette::sensor

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  marionette::sensor::data();  // load outside the timed loops
  marionette::sensor::ratio_reporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}
