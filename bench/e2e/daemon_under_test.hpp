// The daemon an end-to-end tool measures: either a `marionette serve` child process started on
// a config with a fresh data dir (HTTP port 0, sensor port 0, both read back from its output), or
// one already running that is only connected to. Also reads the process's CPU time and RSS from
// /proc and makes plain HTTP calls to its REST API.
// Thread-safety: one owner thread; the accessors are const and safe to call from any thread.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>

namespace marionette::e2e {

struct daemon_options {
  std::filesystem::path binary;      // the marionette executable
  std::filesystem::path config;      // its config (a sensor.tcp stage listening on port 0)
  std::filesystem::path plugin_dir;  // passed as --plugin-dir
};

class daemon_under_test {
 public:
  // Starts the daemon and waits (up to 30 s) for its HTTP and sensor ports. Throws on failure.
  explicit daemon_under_test(const daemon_options& options);
  // Connects to a running daemon; `pid` 0 when its /proc figures are not wanted.
  daemon_under_test(uint16_t http_port, uint16_t sensor_port, pid_t pid);
  ~daemon_under_test();  // SIGTERM, then SIGKILL after 5 s, for a daemon it started
  daemon_under_test(const daemon_under_test&) = delete;
  daemon_under_test& operator=(const daemon_under_test&) = delete;

  uint16_t http_port() const { return http_port_; }
  uint16_t sensor_port() const { return sensor_port_; }
  pid_t pid() const { return pid_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  pid_t pid_ = 0;
  bool owned_ = false;
  uint16_t http_port_ = 0, sensor_port_ = 0;
};

// CPU seconds (user + system) a process has used so far, 0 when unknown.
double process_cpu_seconds(pid_t pid);
// Resident set size in MB, 0 when unknown.
double process_rss_mb(pid_t pid);
// Context switches (voluntary and not) of all of a process's threads so far, 0 when unknown.
uint64_t process_context_switches(pid_t pid);
// CPU seconds this process has used so far.
double own_cpu_seconds();

struct http_reply {
  unsigned status = 0;
  std::string body;
};
// One request over a fresh loopback connection (10 s timeout); status 0 when it failed.
http_reply http_call(uint16_t port, const std::string& method, const std::string& target,
                     const std::string& body = "");

}  // namespace marionette::e2e
