#include "daemon_under_test.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace marionette::e2e {

namespace fs = std::filesystem;
namespace asio = boost::asio;
namespace beast = boost::beast;

namespace {

std::string slurp_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Both ports appear in the daemon's output: the URL on stdout, the sensor's listen line in the log.
bool find_port(const std::string& text, const std::regex& pattern, uint16_t& port) {
  std::smatch m;
  if (!std::regex_search(text, m, pattern)) return false;
  port = static_cast<uint16_t>(std::stoi(m[1]));
  return true;
}

}  // namespace

daemon_under_test::daemon_under_test(const daemon_options& options) : owned_(true) {
  dir_ = fs::temp_directory_path() / ("marionette-e2e-" + std::to_string(::getpid()));
  fs::remove_all(dir_);
  fs::create_directories(dir_ / "data");
  pid_ = ::fork();
  if (pid_ == 0) {
    // Files, not pipes: a pipe nobody drains would block the daemon's logging.
    const int out = ::open((dir_ / "stdout.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open((dir_ / "stderr.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<std::string> args = {
        options.binary.string(), "serve", "--config", options.config.string(), "--port", "0", "--data-dir",
        (dir_ / "data").string()};
    if (!options.plugin_dir.empty()) {
      args.push_back("--plugin-dir");
      args.push_back(options.plugin_dir.string());
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const std::regex url(R"(serving http://[^:]+:([0-9]+)/)");
  const std::regex sensor(R"(listening for a sensor on [^ ]*:([0-9]+))");
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline && (!http_port_ || !sensor_port_)) {
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = 0;
      throw std::runtime_error("the daemon exited at start-up: " + slurp_file(dir_ / "stderr.log"));
    }
    const std::string all = slurp_file(dir_ / "stdout.log") + slurp_file(dir_ / "stderr.log");
    if (!http_port_) find_port(all, url, http_port_);
    if (!sensor_port_) find_port(all, sensor, sensor_port_);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!http_port_ || !sensor_port_)
    throw std::runtime_error("the daemon did not report its ports: " + slurp_file(dir_ / "stderr.log"));
}

daemon_under_test::daemon_under_test(uint16_t http_port, uint16_t sensor_port, pid_t pid)
    : pid_(pid), http_port_(http_port), sensor_port_(sensor_port) {}

daemon_under_test::~daemon_under_test() {
  if (!owned_ || pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (::waitpid(pid_, &status, WNOHANG) != pid_) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

double process_cpu_seconds(pid_t pid) {
  if (pid <= 0) return 0;
  const std::string stat = slurp_file("/proc/" + std::to_string(pid) + "/stat");
  const size_t close = stat.rfind(')');
  if (close == std::string::npos) return 0;
  // After the command name: state is field 3; utime and stime are fields 14 and 15.
  std::istringstream in(stat.substr(close + 2));
  std::string field;
  unsigned long long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {
    if (i == 14) utime = std::stoull(field);
    if (i == 15) stime = std::stoull(field);
  }
  return static_cast<double>(utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

double process_rss_mb(pid_t pid) {
  if (pid <= 0) return 0;
  std::istringstream in(slurp_file("/proc/" + std::to_string(pid) + "/status"));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  return 0;
}

uint64_t process_context_switches(pid_t pid) {
  if (pid <= 0) return 0;
  uint64_t total = 0;
  std::error_code ec;
  const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& task : std::filesystem::directory_iterator(tasks, ec)) {
    std::istringstream in(slurp_file(task.path() / "status"));
    for (std::string line; std::getline(in, line);)
      if (line.rfind("voluntary_ctxt_switches:", 0) == 0 || line.rfind("nonvoluntary_ctxt_switches:", 0) == 0)
        total += std::stoull(line.substr(line.find(':') + 1));
  }
  return total;
}

double own_cpu_seconds() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

http_reply http_call(uint16_t port, const std::string& method, const std::string& target,
                     const std::string& body) {
  try {
    asio::io_context ioc;
    beast::tcp_stream stream(ioc);
    stream.expires_after(std::chrono::seconds(10));
    stream.connect(asio::ip::tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    beast::http::request<beast::http::string_body> req{beast::http::string_to_verb(method), target, 11};
    req.set(beast::http::field::host, "127.0.0.1");
    if (!body.empty()) req.set(beast::http::field::content_type, "application/json");
    req.body() = body;
    req.prepare_payload();
    beast::http::write(stream, req);
    beast::flat_buffer buffer;
    beast::http::response_parser<beast::http::string_body> parser;
    parser.body_limit(64 * 1024 * 1024);
    beast::http::read(stream, buffer, parser);
    return {parser.get().result_int(), parser.get().body()};
  } catch (const std::exception&) {
    return {};
  }
}

}  // namespace marionette::e2e
