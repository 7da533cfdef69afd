// End-to-end latency benchmark: the real daemon (sensor.tcp -> fusion -> recognizer ->
// synthesizer, bench/e2e/latency.json, with the demo's templates and mappings loaded) is fed
// recorded samples over TCP, each with a unique sensor time t, while WebSocket clients in this
// process time every pose frame from the moment its sample was sent. Prints p50/p99/max, the
// share of samples that reached each client as a pose, the daemon's CPU and RSS and this
// process's CPU, for each input rate and client count. --isolation adds runs with one client that
// stops reading, one that reads slowly, and clients that connect and disconnect in a loop.
// --soak-minutes streams at 100 Hz to 100 clients with template and mapping edits, samples RSS,
// latency and the daemon's CPU every 10 s (5 s in a soak under 5 minutes) and fails on growth.
// --edits runs each case a second time beside an edit storm (template examples every 50 ms, a
// whole import every second, a mapping edit every 200 ms): "beside" says "edits".
//
//   marionette_e2e_latency --rates 100,1000 --clients 1,100,1000 --seconds 5 --runs 3 --isolation
#include <fmt/format.h>
#include <sys/resource.h>

#include <unistd.h>
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "daemon_under_test.hpp"
#include "pose_clients.hpp"
#include "sensor_feed.hpp"

namespace fs = std::filesystem;
namespace asio = boost::asio;
using nlohmann::json;
using namespace marionette::e2e;

namespace {

// What one run of the matrix is.
struct round_spec {
  double rate = 100;
  int clients = 100;
  std::string scenario = "baseline";  // baseline | stalled | slow | churn | edits
  std::string encoding = "json";      // json | binary (/ws?encoding=)
  std::string target() const {
    return encoding == "json" ? "/ws?topics=pose" : "/ws?topics=pose&encoding=" + encoding;
  }
};

// What one run measured, over the well-behaved clients only.
struct round_figures {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  double delivered = 0;         // poses received / (samples sent x clients)
  double daemon_cpu = 0;        // CPU seconds per second
  double client_cpu = 0;        // this process, sender included
  double daemon_switches = 0;   // the daemon's context switches per second, all threads
  double daemon_rss_mb = 0;     // at the end of the round
  size_t connected = 0;         // well-behaved clients that got the skeleton
  double churn_per_s = 0;       // connect-disconnect cycles per second (churn)
  uint64_t poses_replaced = 0;  // the daemon's count, during the round
  uint64_t stalled_closed = 0;
  uint64_t edits = 0, edits_refused = 0;  // the edit storm's (edits)
};

double percentile(std::vector<float>& v, double p) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

json client_counters(uint16_t port) {
  const http_reply r = http_call(port, "GET", "/api/pipeline");
  const json j = json::parse(r.body, nullptr, false);
  return j.is_object() && j.contains("clients") ? j["clients"] : json::object();
}

uint64_t counter_delta(const json& before, const json& after, const char* name) {
  const uint64_t a = after.value(name, uint64_t{0}), b = before.value(name, uint64_t{0});
  return a > b ? a - b : 0;
}

template <class Pred>
bool wait_for(Pred pred, std::chrono::seconds within) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The clients of one round and the threads that run them.
class client_set {
 public:
  client_set(uint16_t port, const round_spec& spec, int threads) : guard_(asio::make_work_guard(ioc_)) {
    for (int i = 0; i < threads; ++i) pool_.emplace_back([this] { ioc_.run(); });
    for (int i = 0; i < spec.clients; ++i) {
      readers_.push_back(std::make_shared<pose_client>(ioc_, client_behaviour::reads, spec.target()));
      readers_.back()->start(port);
    }
    wait_for([this] { return ready() + failed() == readers_.size(); }, std::chrono::seconds(60));
    if (spec.scenario == "stalled" || spec.scenario == "slow") {
      odd_ = std::make_shared<pose_client>(
          ioc_, spec.scenario == "stalled" ? client_behaviour::stops_reading : client_behaviour::reads_slowly,
          spec.target());
      odd_->start(port);
      wait_for([this] { return odd_->ready || odd_->failed; }, std::chrono::seconds(10));
    }
    if (spec.scenario == "churn") {
      churn_ = std::make_unique<churn_driver>(ioc_, port, 20);
      churn_->start();
    }
  }
  ~client_set() {
    if (!pool_.empty()) stop();
  }

  void measure(const std::shared_ptr<const sample_block>& block) {
    for (auto& c : readers_) c->measure(block);
  }
  size_t ready() const {
    return static_cast<size_t>(
        std::count_if(readers_.begin(), readers_.end(), [](auto& c) { return c->ready.load(); }));
  }
  size_t failed() const {
    return static_cast<size_t>(
        std::count_if(readers_.begin(), readers_.end(), [](auto& c) { return c->failed.load(); }));
  }
  uint64_t churn_cycles() const { return churn_ ? churn_->cycles() : 0; }
  // The latencies timed so far, leaving the clients' lists empty; while running.
  std::vector<float> take_latencies() {
    std::vector<float> all;
    for (auto& c : readers_) {
      const std::vector<float> v = c->take_latencies();
      all.insert(all.end(), v.begin(), v.end());
    }
    return all;
  }
  // Every latency of every well-behaved client; only after stop().
  std::vector<float> latencies() const {
    std::vector<float> all;
    for (auto& c : readers_) all.insert(all.end(), c->latencies_us.begin(), c->latencies_us.end());
    return all;
  }
  void stop() {
    for (auto& c : readers_) c->close();
    if (odd_) odd_->close();
    if (churn_) churn_->stop();
    guard_.reset();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ioc_.stop();
    for (auto& t : pool_) t.join();
    pool_.clear();
  }

 private:
  asio::io_context ioc_;
  asio::executor_work_guard<asio::io_context::executor_type> guard_;
  std::vector<std::thread> pool_;
  std::vector<std::shared_ptr<pose_client>> readers_;
  std::shared_ptr<pose_client> odd_;
  std::unique_ptr<churn_driver> churn_;
};

std::string read_text(const fs::path& p);

// The edit storm of issue 16, on its own thread beside a measured run ("edits"): an example added
// to a template class every 50 ms, the whole demo set imported again (replace) every second, and a
// mapping's alpha changed every 200 ms. Each edit waits for its reply, as a client would.
class edit_storm {
 public:
  edit_storm(uint16_t port, const fs::path& demo) : port_(port) {
    json set = json::parse(read_text(demo / "templates.json"));
    const json& first = set["classes"].at(0);
    class_ = first["name"].get<std::string>();
    example_ = first["examples"].at(0);
    example_.erase("id");
    example_.erase("adapted");
    set["replace"] = true;
    import_ = set.dump();
    mapping_ = json::parse(read_text(demo / "mappings.json"))["mappings"].at(0);
    thread_ = std::thread([this] { run(); });
  }
  ~edit_storm() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  uint64_t edits() const { return edits_; }
  uint64_t refused() const { return refused_; }

 private:
  void run() {
    auto next = std::chrono::steady_clock::now();
    for (uint64_t tick = 0; !stop_; ++tick) {
      if (tick % 20 == 0) check(http_call(port_, "POST", "/api/templates", import_));
      check(http_call(port_, "POST", "/api/templates/" + class_ + "/examples", example_.dump()));
      if (tick % 4 == 0) {
        json m = mapping_;
        m["alpha"] = tick % 8 ? 0.6 : 0.4;
        check(http_call(port_, "PUT", "/api/mappings/" + m["id"].get<std::string>(), m.dump()));
      }
      next += std::chrono::milliseconds(50);
      std::this_thread::sleep_until(next);
    }
  }
  void check(const http_reply& r) {
    ++edits_;
    if (r.status / 100 == 2) return;
    if (refused_++ < 5) fmt::print(stderr, "edit refused: {} {}\n", r.status, r.body.substr(0, 200));
  }

  uint16_t port_;
  std::string class_, import_;
  json example_, mapping_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> edits_{0}, refused_{0};
  std::thread thread_;
};

round_figures run_round(const daemon_under_test& daemon, sensor_feed& feed, const round_spec& spec,
                        double seconds, int threads, const fs::path& demo) {
  client_set clients(daemon.http_port(), spec, threads);
  round_figures f;
  f.connected = clients.ready();
  // Let the misbehaving client build up its backlog before the timing starts.
  if (spec.scenario != "baseline") std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const json before = client_counters(daemon.http_port());
  auto block = std::make_shared<sample_block>(feed.next_t(), 1.0 / spec.rate,
                                              static_cast<size_t>(spec.rate * seconds));
  clients.measure(block);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double d0 = process_cpu_seconds(daemon.pid()), c0 = own_cpu_seconds();
  const uint64_t cs0 = process_context_switches(daemon.pid());
  const uint64_t churn0 = clients.churn_cycles();
  std::unique_ptr<edit_storm> storm;
  if (spec.scenario == "edits") storm = std::make_unique<edit_storm>(daemon.http_port(), demo);
  const auto t0 = std::chrono::steady_clock::now();
  feed.send_block(*block);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last poses in flight
  if (storm) {
    storm->stop();
    f.edits = storm->edits();
    f.edits_refused = storm->refused();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.daemon_cpu = (process_cpu_seconds(daemon.pid()) - d0) / wall;
  f.client_cpu = (own_cpu_seconds() - c0) / wall;
  f.daemon_switches = static_cast<double>(process_context_switches(daemon.pid()) - cs0) / wall;
  f.churn_per_s = static_cast<double>(clients.churn_cycles() - churn0) / wall;
  f.daemon_rss_mb = process_rss_mb(daemon.pid());
  const json after = client_counters(daemon.http_port());
  f.poses_replaced = counter_delta(before, after, "poses_replaced");
  f.stalled_closed = counter_delta(before, after, "stalled_closed");
  clients.stop();
  std::vector<float> lat = clients.latencies();
  f.delivered = static_cast<double>(lat.size()) /
                (static_cast<double>(block->count()) * static_cast<double>(std::max<size_t>(f.connected, 1)));
  f.p50_ms = percentile(lat, 0.50) / 1000.0;
  f.p99_ms = percentile(lat, 0.99) / 1000.0;
  f.max_ms = lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end()) / 1000.0;
  return f;
}

// The median of a figure over the runs of one spec, with its smallest and largest value.
struct spread {
  double median = 0, low = 0, high = 0;
};
spread spread_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v.front(), v.back()};
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return s.str();
}

// The demo's gesture classes and mappings, so the recognizer and synthesizer do their real work.
void load_demo_state(uint16_t port, const fs::path& demo) {
  const http_reply t = http_call(port, "POST", "/api/templates", read_text(demo / "templates.json"));
  if (t.status / 100 != 2)
    throw std::runtime_error(fmt::format("importing templates: {} {}", t.status, t.body));
  const json mappings = json::parse(read_text(demo / "mappings.json"));
  for (const json& m : mappings["mappings"]) {
    const http_reply r = http_call(port, "POST", "/api/mappings", m.dump());
    if (r.status / 100 != 2)
      throw std::runtime_error(fmt::format("posting a mapping: {} {}", r.status, r.body));
  }
}

// Template and mapping edits on another thread while the soak streams, as a user tuning would:
// thresholds and a mapping's alpha go back and forth, a spare mapping comes and goes.
class state_editor {
 public:
  state_editor(uint16_t port, const fs::path& demo) : port_(port) {
    mapping_ = json::parse(read_text(demo / "mappings.json"))["mappings"][0];
    const json templates = json::parse(read_text(demo / "templates.json"));
    for (const json& c : templates["classes"]) names_.push_back(c["name"]);
    if (names_.empty()) throw std::runtime_error("no template classes in the demo data");
    thread_ = std::thread([this] { run(); });
  }
  ~state_editor() {
    stop_ = true;
    thread_.join();
  }
  uint64_t edits() const { return edits_; }
  uint64_t refused() const { return refused_; }

 private:
  void run() {
    for (uint64_t i = 0; !stop_; ++i) {
      const bool odd = i % 2;
      json m = mapping_;
      m["alpha"] = odd ? 0.6 : 0.4;
      check(http_call(port_, "PUT", "/api/mappings/" + m["id"].get<std::string>(), m.dump()));
      check(http_call(port_, "PUT", "/api/templates/" + names_[i % names_.size()],
                      json{{"threshold", odd ? 2.0 : 3.0}}.dump()));
      json spare = mapping_;
      spare["id"] = "soak-spare";
      check(odd ? http_call(port_, "DELETE", "/api/mappings/soak-spare")
                : http_call(port_, "POST", "/api/mappings", spare.dump()));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  void check(const http_reply& r) {
    ++edits_;
    if (r.status / 100 != 2) {
      ++refused_;
      fmt::print(stderr, "edit refused: {} {}\n", r.status, r.body);
    }
  }

  uint16_t port_;
  json mapping_;
  std::vector<std::string> names_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> edits_{0}, refused_{0};
  std::thread thread_;
};

int run_soak(const daemon_under_test& daemon, sensor_feed& feed, const fs::path& demo, double minutes,
             int threads) {
  // 10 s windows; 5 s in a short (CI) soak, so that each third of it holds several windows and
  // the growth check compares medians, not one window against another.
  const double window_s = minutes >= 5 ? 10.0 : 5.0;
  const int windows = std::max(4, static_cast<int>(minutes * 60.0 / window_s + 0.5));
  const auto samples_per_window = static_cast<size_t>(window_s * 100.0);
  round_spec spec{100, 100, "baseline"};
  client_set clients(daemon.http_port(), spec, threads);
  if (clients.ready() != 100) {
    fmt::print(stderr, "soak: only {} of 100 clients connected\n", clients.ready());
    return 1;
  }
  state_editor editor(daemon.http_port(), demo);
  std::vector<double> rss, p99;
  fmt::print("window    s  rss_mb  p50_ms  p99_ms  max_ms  delivered  dmn_cpu\n");
  // Each window times its own block; its latencies are read from the clients after the window.
  for (int w = 0; w < windows; ++w) {
    auto block = std::make_shared<sample_block>(feed.next_t(), 0.01, samples_per_window);
    clients.measure(block);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    const double cpu0 = process_cpu_seconds(daemon.pid());
    const auto t0 = std::chrono::steady_clock::now();
    feed.send_block(*block);
    const double cpu = (process_cpu_seconds(daemon.pid()) - cpu0) /
                       std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    rss.push_back(process_rss_mb(daemon.pid()));
    clients.measure(nullptr);
    std::vector<float> lat = clients.take_latencies();
    const double share = static_cast<double>(lat.size()) / (static_cast<double>(samples_per_window) * 100.0);
    p99.push_back(percentile(lat, 0.99) / 1000.0);
    fmt::print("{:6} {:4.0f} {:7.1f} {:7.3f} {:7.3f} {:7.2f} {:9.1f}% {:8.2f}\n", w + 1, (w + 1) * window_s,
               rss.back(), percentile(lat, 0.5) / 1000.0, p99.back(),
               lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end()) / 1000.0, share * 100, cpu);
    std::fflush(stdout);
  }
  clients.stop();
  // Growth: the last window against the second (the first includes warm-up and first loads).
  const double rss_base = rss[1], rss_last = rss.back();
  const double rss_limit = rss_base + std::max(10.0, 0.2 * rss_base);
  std::vector<double> first(p99.begin() + 1, p99.begin() + 1 + std::max<size_t>(1, (p99.size() - 1) / 3));
  std::vector<double> last(p99.end() - static_cast<std::ptrdiff_t>(first.size()), p99.end());
  const double p99_first = spread_of(first).median, p99_last = spread_of(last).median;
  fmt::print(
      "edits: {} ({} refused); RSS {:.1f} -> {:.1f} MB (limit {:.1f}); p99 median {:.3f} -> {:.3f} ms\n",
      editor.edits(), editor.refused(), rss_base, rss_last, rss_limit, p99_first, p99_last);
  bool ok = true;
  if (rss_last > rss_limit) ok = (fmt::print("FAIL: RSS grew\n"), false);
  if (p99_last > 4 * p99_first + 1.0) ok = (fmt::print("FAIL: p99 latency grew\n"), false);
  if (editor.refused() > 0) ok = (fmt::print("FAIL: edits were refused\n"), false);
  fmt::print("{}\n", ok ? "soak: ok" : "soak: FAILED");
  return ok ? 0 : 1;
}

std::vector<double> parse_list(const std::string& text) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::stod(item));
  return v;
}

fs::path own_dir() { return fs::canonical("/proc/self/exe").parent_path(); }

// One daemon being measured, with its own sensor connection.
struct subject {
  std::string label;  // "test" or "baseline"
  std::unique_ptr<daemon_under_test> daemon;
  std::unique_ptr<sensor_feed> feed;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"End-to-end latency of the marionette daemon: sensor sample sent to pose received"};
  std::string rates = "100,1000", client_counts = "1,100,1000", encodings = "json";
  double seconds = 5, soak_minutes = 0;
  int runs = 1, threads = 1;
  bool isolation = false, json_out = false;
  fs::path source_dir = fs::current_path(), binary, plugin_dir, config;
  uint16_t port = 0, sensor_port = 0;
  pid_t pid = 0;
  app.add_option("--rates", rates, "Sensor rates in Hz, comma-separated")->capture_default_str();
  app.add_option("--clients", client_counts, "WebSocket client counts, comma-separated")
      ->capture_default_str();
  app.add_option("--seconds", seconds, "Samples sent per run, in seconds at the rate")->capture_default_str();
  app.add_option("--encodings", encodings, "Pose encodings on /ws: json, binary or both")
      ->capture_default_str();
  app.add_option("--runs", runs, "Runs of each case (the median is reported)")->capture_default_str();
  app.add_option("--threads", threads, "Client I/O threads")->capture_default_str();
  app.add_flag("--isolation", isolation,
               "Also 100 Hz x 100 clients beside a stalled, a slow and churning clients");
  app.add_option("--soak-minutes", soak_minutes, "Soak instead: 100 Hz to 100 clients with edits");
  bool edits = false;
  app.add_flag("--edits", edits,
               "Also run each case beside an edit storm: a template example every 50 ms, a whole "
               "template import every second, a mapping edit every 200 ms");
  app.add_option("--source-dir", source_dir, "The repository (config and demo data)")->capture_default_str();
  app.add_option("--marionette", binary,
                 "The daemon binary (default: bin/marionette beside this tool's dir)");
  fs::path baseline_binary;
  app.add_option("--baseline-marionette", baseline_binary,
                 "A second daemon binary to compare with: each run alternates between the two (same "
                 "config), and a ratio row (test / baseline) follows each case");
  app.add_option("--plugin-dir", plugin_dir,
                 "Plugin directory for a binary with none beside it (<bin>/../plugins is used when it "
                 "exists; default: plugins/ in the build dir)");
  app.add_option("--config", config, "Daemon config (default: bench/e2e/latency.json)");
  app.add_option("--port", port, "Connect to a running daemon's HTTP port instead of starting one");
  app.add_option("--sensor-port", sensor_port, "With --port: its sensor.tcp port");
  app.add_option("--pid", pid, "With --port: its process id, for CPU and RSS");
  app.add_flag("--json", json_out, "One JSON object per run on stdout");
  CLI11_PARSE(app, argc, argv);

  // 1,000 clients need more descriptors than the usual soft limit, here and in the daemon.
  rlimit lim{};
  if (::getrlimit(RLIMIT_NOFILE, &lim) == 0) {
    lim.rlim_cur = lim.rlim_max;
    ::setrlimit(RLIMIT_NOFILE, &lim);
  }
  const fs::path build = own_dir().parent_path();  // the tool lives in <build>/bench
  if (binary.empty()) binary = build / "bin" / "marionette";
  if (plugin_dir.empty()) plugin_dir = build / "plugins";
  if (config.empty()) config = source_dir / "bench" / "e2e" / "latency.json";
  const fs::path demo = source_dir / "data" / "demo";

  try {
    // The daemon resolves the config's relative paths (clips) against its working directory.
    fs::current_path(source_dir);
    const auto start_subject = [&](std::string label, const fs::path& bin) {
      subject sub{std::move(label), nullptr, std::make_unique<sensor_feed>(demo / "digits-replay.csv")};
      // Each binary with the plugins built beside it (a daemon refuses plugins of a newer ABI).
      const fs::path beside = bin.parent_path().parent_path() / "plugins";
      const fs::path plugins = fs::is_directory(beside) ? beside : plugin_dir;
      sub.daemon = port ? std::make_unique<daemon_under_test>(port, sensor_port, pid)
                        : std::make_unique<daemon_under_test>(daemon_options{bin, config, plugins});
      if (!port) load_demo_state(sub.daemon->http_port(), demo);
      sub.feed->connect(sub.daemon->sensor_port());
      // Warm-up: a second of samples with no client, so first-use costs are not in the figures.
      sample_block warm(sub.feed->next_t(), 0.01, 100);
      sub.feed->send_block(warm);
      return sub;
    };
    std::vector<subject> subjects;
    if (!baseline_binary.empty()) subjects.push_back(start_subject("baseline", baseline_binary));
    subjects.push_back(start_subject("test", binary));
    if (soak_minutes > 0)
      return run_soak(*subjects.back().daemon, *subjects.back().feed, demo, soak_minutes, threads);

    std::vector<round_spec> specs;
    std::vector<std::string> encoding_list;
    std::stringstream encoding_text(encodings);
    for (std::string e; std::getline(encoding_text, e, ',');) encoding_list.push_back(e);
    for (const std::string& e : encoding_list)
      for (double r : parse_list(rates))
        for (double n : parse_list(client_counts)) {
          specs.push_back({r, static_cast<int>(n), "baseline", e});
          if (edits) specs.push_back({r, static_cast<int>(n), "edits", e});
        }
    if (isolation)
      for (const char* s : {"baseline", "stalled", "slow", "churn"}) specs.push_back({100, 100, s, "json"});
    if (!json_out)
      fmt::print("{:>5} {:>7} {:<6} {:<9} {:>7} {:>7} {:>16} {:>8} {:>10} {:>8} {:>8} {:>9} {:>9} {:>10}\n",
                 "Hz", "clients", "enc", "beside", "p50 ms", "p99 ms", "p99 spread", "max ms", "delivered",
                 "dmn CPU", "dmn RSS", "clnt CPU", "dmn cs/s", "extra");
    for (const round_spec& spec : specs) {
      // With a baseline, the runs alternate between the two daemons, so both see the same load.
      std::vector<std::vector<round_figures>> by_subject(subjects.size());
      for (int i = 0; i < runs; ++i)
        for (size_t k = 0; k < subjects.size(); ++k)
          by_subject[k].push_back(
              run_round(*subjects[k].daemon, *subjects[k].feed, spec, seconds, threads, demo));
      std::vector<spread> p50s, p99s, cpus, switches;
      for (size_t k = 0; k < subjects.size(); ++k) {
        const auto& all = by_subject[k];
        auto pick = [&](double round_figures::*m) {
          std::vector<double> v;
          for (auto& f : all) v.push_back(f.*m);
          return spread_of(v);
        };
        const spread p50 = pick(&round_figures::p50_ms), p99 = pick(&round_figures::p99_ms),
                     mx = pick(&round_figures::max_ms), del = pick(&round_figures::delivered),
                     dcpu = pick(&round_figures::daemon_cpu), rss = pick(&round_figures::daemon_rss_mb),
                     ccpu = pick(&round_figures::client_cpu), churn = pick(&round_figures::churn_per_s),
                     dcs = pick(&round_figures::daemon_switches);
        p50s.push_back(p50), p99s.push_back(p99), cpus.push_back(dcpu), switches.push_back(dcs);
        std::string extra;
        if (spec.scenario == "churn") extra = fmt::format("{:.0f} conn/s", churn.median);
        if (spec.scenario == "stalled") extra = fmt::format("{} closed", all.back().stalled_closed);
        if (spec.scenario == "edits")
          extra = fmt::format("{} edits{}", all.back().edits,
                              all.back().edits_refused ? fmt::format(", {} refused", all.back().edits_refused)
                                                       : std::string());
        if (json_out) {
          std::printf("%s\n", json{{"daemon", subjects[k].label},
                                   {"rate_hz", spec.rate},
                                   {"clients", spec.clients},
                                   {"beside", spec.scenario},
                                   {"encoding", spec.encoding},
                                   {"runs", runs},
                                   {"connected", all.back().connected},
                                   {"p50_ms", p50.median},
                                   {"p99_ms", p99.median},
                                   {"p99_ms_low", p99.low},
                                   {"p99_ms_high", p99.high},
                                   {"max_ms", mx.median},
                                   {"delivered", del.median},
                                   {"daemon_cpu_s_per_s", dcpu.median},
                                   {"daemon_rss_mb", rss.median},
                                   {"client_cpu_s_per_s", ccpu.median},
                                   {"daemon_context_switches_per_s", dcs.median},
                                   {"churn_connections_per_s", churn.median},
                                   {"poses_replaced", all.back().poses_replaced},
                                   {"edits", all.back().edits},
                                   {"edits_refused", all.back().edits_refused}}
                                  .dump()
                                  .c_str());
        } else {
          if (subjects.size() > 1) extra = subjects[k].label + (extra.empty() ? "" : " " + extra);
          fmt::print(
              "{:5.0f} {:7} {:<6} {:<9} {:7.3f} {:7.3f} {:>16} {:8.2f} {:9.1f}% {:8.2f} {:8.1f} {:9.2f} "
              "{:9.0f} "
              "{:>10}\n",
              spec.rate, spec.clients, spec.encoding, spec.scenario, p50.median, p99.median,
              fmt::format("{:.3f}-{:.3f}", p99.low, p99.high), mx.median, del.median * 100, dcpu.median,
              rss.median, ccpu.median, dcs.median, extra);
        }
      }
      // test / baseline of the medians.
      if (subjects.size() > 1 && !json_out) {
        const auto ratio = [](const spread& t, const spread& b) {
          return b.median > 0 ? t.median / b.median : 0;
        };
        fmt::print(
            "{:5} {:7} {:<6} {:<9} {:7.3f} {:7.3f} {:>16} {:>8} {:>10} {:8.2f} {:>8} {:>9} {:9.2f} {:>10}\n",
            "", "", "", "", ratio(p50s[1], p50s[0]), ratio(p99s[1], p99s[0]), "", "", "",
            ratio(cpus[1], cpus[0]), "", "", ratio(switches[1], switches[0]), "test/base");
      }
      std::fflush(stdout);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "marionette_e2e_latency: {}\n", e.what());
    return 2;
  }
  return 0;
}
