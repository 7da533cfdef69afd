// Test support: runs the real `marionette serve` binary as a child process on a free port with
// a config written for the test, and talks to it over real sockets (HTTP and WebSocket).
#pragma once

#include <sys/types.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace marionette::testing {

// The config of a daemon under test: test plugins loaded, a temp data dir, port 0.
nlohmann::json test_config(const nlohmann::json& pipeline);

// How the daemon process is started, beyond its config and arguments.
struct daemon_options {
  std::optional<unsigned long> max_open_files;    // RLIMIT_NOFILE (soft and hard), as `ulimit -n`
  std::optional<std::filesystem::path> data_dir;  // instead of a fresh folder in the test's temp dir
  std::optional<std::filesystem::path> binary;    // another marionette binary than this build's
};

// The path of a marionette binary built without sanitizers: $MARIONETTE_UNSANITIZED_BIN, else
// the Release tree scripts/test builds first (build/bin/marionette); nullopt when neither exists.
std::optional<std::filesystem::path> unsanitized_binary();

class daemon_process {
 public:
  // Writes `config` to a temp file and starts the daemon on it with --port 0. Waits for the line
  // that prints the URL (the port is read from it). Throws if the daemon exits first.
  explicit daemon_process(const nlohmann::json& config, std::vector<std::string> extra_args = {},
                          daemon_options options = {});
  ~daemon_process();  // SIGKILL if still running

  uint16_t port() const { return port_; }
  pid_t pid() const { return pid_; }
  const std::filesystem::path& dir() const { return dir_; }

  // Sends `sig` and waits up to `timeout` for the exit; returns the exit status (or -1 on
  // timeout, after which the process is killed). `elapsed` receives the time it took.
  int stop(int sig, std::chrono::milliseconds timeout, std::chrono::milliseconds* elapsed = nullptr);
  std::string stderr_text() const;

 private:
  std::filesystem::path dir_;
  pid_t pid_ = -1;
  uint16_t port_ = 0;
};

// Runs the binary with arguments to completion; returns exit status and captured output.
struct run_result {
  int status;
  std::string out, err;
};
run_result run_marionette(const std::vector<std::string>& args,
                          std::chrono::seconds timeout = std::chrono::seconds(30));

struct http_result {
  unsigned status = 0;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  nlohmann::json json() const { return nlohmann::json::parse(body); }
};

// The answer to a WebSocket upgrade of `target` with extra `headers` (an Origin, say): its status
// (101 when accepted) and, when refused, its body. The connection is closed after.
http_result ws_upgrade(uint16_t port, const std::string& target,
                       const std::map<std::string, std::string>& headers);

// One HTTP/1.1 request over a fresh connection.
http_result http_request(uint16_t port, const std::string& method, const std::string& target,
                         const std::string& body = "", std::map<std::string, std::string> headers = {});
inline http_result http_get(uint16_t port, const std::string& target) {
  return http_request(port, "GET", target);
}

// Sends raw bytes and returns everything the server sends back until it closes (or timeout).
std::string raw_exchange(uint16_t port, const std::string& bytes,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(3000));

// A blocking WebSocket client with a read timeout.
class ws_client {
 public:
  ws_client(uint16_t port, const std::string& target, int receive_buffer = 0,
            const std::map<std::string, std::string>& headers = {});
  // The next text message, or nullopt on timeout or close (after either, the client is done).
  std::optional<std::string> read(std::chrono::milliseconds timeout);
  std::optional<nlohmann::json> read_json(std::chrono::milliseconds timeout);
  void send(const std::string& text);
  // The close code the server sent (after read() returned nullopt because of a close).
  std::optional<unsigned> close_code() const { return close_code_; }
  // Stops reading: the socket stays open with its buffers full.
  boost::asio::ip::tcp::socket& socket() { return ws_.next_layer(); }

 private:
  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
  boost::beast::flat_buffer buffer_;
  std::optional<unsigned> close_code_;
};

// Reads until `pred(json)` holds or the deadline passes; returns the matching message.
template <class Pred>
std::optional<nlohmann::json> read_until(ws_client& c, std::chrono::milliseconds within, Pred pred) {
  const auto deadline = std::chrono::steady_clock::now() + within;
  while (std::chrono::steady_clock::now() < deadline) {
    auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    auto m = c.read_json(std::max(left, std::chrono::milliseconds(1)));
    if (!m) return std::nullopt;
    if (pred(*m)) return m;
  }
  return std::nullopt;
}

}  // namespace marionette::testing
