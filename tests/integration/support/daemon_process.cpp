#include "daemon_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace marionette::testing {

namespace daemon_process_detail {

// In a forked child before exec: the test's sockets and ptys must not live on in the daemon (a
// device it holds open is never unplugged, a server it holds never closes).
void close_inherited_descriptors() {
  if (::close_range(3, ~0u, 0) == 0) return;
  for (int fd = 3; fd < 65536; ++fd) ::close(fd);
}

}  // namespace daemon_process_detail

using daemon_process_detail::close_inherited_descriptors;

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace fs = std::filesystem;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace {

const std::string binary = std::string(MARIONETTE_BINARY_DIR) + "/bin/marionette";

// Where temp dirs go: $TMPDIR or /tmp.
fs::path temp_root() {
  const char* t = std::getenv("TMPDIR");
  return t && *t ? t : "/tmp";
}

fs::path fresh_dir() {
  static std::atomic<int> n{0};
  fs::path d = temp_root() / ("marionette-it-" + std::to_string(::getpid()) + "-" + std::to_string(n++));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void set_timeout(int fd, std::chrono::milliseconds t) {
  timeval tv{};
  tv.tv_sec = static_cast<time_t>(t.count() / 1000);
  tv.tv_usec = static_cast<suseconds_t>((t.count() % 1000) * 1000);
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
}

}  // namespace

json test_config(const json& pipeline) {
  return {{"server", {{"bind", "127.0.0.1"}, {"port", 0}}},
          {"plugin_dirs", {std::string(MARIONETTE_BINARY_DIR) + "/tests/plugins"}},
          {"pipeline", pipeline}};
}

daemon_process::daemon_process(const json& config, std::vector<std::string> extra_args,
                               daemon_options options)
    : dir_(fresh_dir()) {
  json cfg = config;
  if (!cfg.contains("server")) cfg["server"] = json::object();
  cfg["server"]["data_dir"] = options.data_dir ? options.data_dir->string() : (dir_ / "data").string();
  if (!cfg["server"].contains("web_root"))
    cfg["server"]["web_root"] = std::string(MARIONETTE_SOURCE_DIR) + "/web";
  std::ofstream(dir_ / "config.json") << cfg.dump(2);

  int out[2];
  if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
  pid_ = ::fork();
  if (pid_ == 0) {
    ::dup2(out[1], 1);
    const int err = ::open((dir_ / "stderr.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(err, 2);
    close_inherited_descriptors();
    if (options.max_open_files) {
      const rlimit limit{*options.max_open_files, *options.max_open_files};
      ::setrlimit(RLIMIT_NOFILE, &limit);
    }
    const std::string program = options.binary ? options.binary->string() : binary;
    std::vector<std::string> args = {program,  "serve", "--config", (dir_ / "config.json").string(),
                                     "--port", "0"};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(out[1]);
  // Wait for "marionette: serving http://127.0.0.1:PORT/".
  std::string text;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  const std::regex url(R"(serving http://[^:]+:([0-9]+)/)");
  std::smatch m;
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{out[0], POLLIN, 0};
    if (::poll(&p, 1, 100) > 0) {
      char buf[512];
      const ssize_t n = ::read(out[0], buf, sizeof buf);
      if (n <= 0) break;
      text.append(buf, static_cast<size_t>(n));
      if (std::regex_search(text, m, url)) {
        port_ = static_cast<uint16_t>(std::stoi(m[1]));
        break;
      }
    }
  }
  ::close(out[0]);
  if (port_ == 0) {
    int status = 0;
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
    throw std::runtime_error("the daemon did not start: " + stderr_text());
  }
}

std::optional<fs::path> unsanitized_binary() {
  const char* given = std::getenv("MARIONETTE_UNSANITIZED_BIN");
  const fs::path path =
      given && *given ? fs::path(given) : fs::path(MARIONETTE_SOURCE_DIR) / "build/bin/marionette";
  if (!fs::exists(path)) return std::nullopt;
  return path;
}

daemon_process::~daemon_process() {
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
}

int daemon_process::stop(int sig, std::chrono::milliseconds timeout, std::chrono::milliseconds* elapsed) {
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(pid_, sig);
  int status = 0;
  while (std::chrono::steady_clock::now() - t0 < timeout) {
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      if (elapsed)
        *elapsed =
            std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid_, SIGKILL);
  ::waitpid(pid_, &status, 0);
  pid_ = -1;
  return -1;
}

std::string daemon_process::stderr_text() const { return read_all(dir_ / "stderr.log"); }

run_result run_marionette(const std::vector<std::string>& args, std::chrono::seconds timeout) {
  const fs::path dir = fresh_dir();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open((dir / "out").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open((dir / "err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    close_inherited_descriptors();
    std::vector<std::string> all = {binary};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (::waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() - t0 > timeout) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return {-1, read_all(dir / "out"), read_all(dir / "err")};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_all(dir / "out"),
          read_all(dir / "err")};
}

http_result http_request(uint16_t port, const std::string& method, const std::string& target,
                         const std::string& body, std::map<std::string, std::string> headers) {
  asio::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  set_timeout(socket.native_handle(), std::chrono::milliseconds(10000));
  beast::http::request<beast::http::string_body> req{beast::http::string_to_verb(method), target, 11};
  req.set(beast::http::field::host, "127.0.0.1");
  for (const auto& [k, v] : headers) req.set(k, v);
  if (!body.empty() && !headers.count("Content-Type"))
    req.set(beast::http::field::content_type, "application/json");
  req.body() = body;
  req.prepare_payload();
  beast::http::write(socket, req);
  beast::flat_buffer buffer;
  beast::http::response_parser<beast::http::string_body> parser;
  parser.body_limit(64 * 1024 * 1024);
  if (method == "HEAD") parser.skip(true);
  beast::http::read(socket, buffer, parser);
  const auto& res = parser.get();
  http_result r;
  r.status = res.result_int();
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers[name] = std::string(f.value());
  }
  r.body = res.body();
  return r;
}

std::string raw_exchange(uint16_t port, const std::string& bytes, std::chrono::milliseconds timeout) {
  asio::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  set_timeout(socket.native_handle(), timeout);
  beast::error_code ec;
  asio::write(socket, asio::buffer(bytes), ec);
  std::string out;
  char buf[4096];
  for (;;) {
    const size_t n = socket.read_some(asio::buffer(buf), ec);
    if (ec) break;
    out.append(buf, n);
  }
  return out;
}

ws_client::ws_client(uint16_t port, const std::string& target, int receive_buffer,
                     const std::map<std::string, std::string>& headers)
    : ws_(ioc_) {
  auto& s = ws_.next_layer();
  s.open(tcp::v4());
  if (receive_buffer > 0) s.set_option(asio::socket_base::receive_buffer_size(receive_buffer));
  s.connect({asio::ip::make_address("127.0.0.1"), port});
  ws_.set_option(beast::websocket::stream_base::decorator([headers](beast::websocket::request_type& req) {
    for (const auto& [k, v] : headers) req.set(k, v);
  }));
  ws_.handshake("127.0.0.1:" + std::to_string(port), target);
}

http_result ws_upgrade(uint16_t port, const std::string& target,
                       const std::map<std::string, std::string>& headers) {
  std::string request = "GET " + target + " HTTP/1.1\r\n";
  if (!headers.count("Host")) request += "Host: 127.0.0.1:" + std::to_string(port) + "\r\n";
  request +=
      "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
      "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n";
  for (const auto& [k, v] : headers) request += k + ": " + v + "\r\n";
  request += "\r\n";
  asio::io_context ioc;
  tcp::socket socket(ioc);
  socket.connect({asio::ip::make_address("127.0.0.1"), port});
  set_timeout(socket.native_handle(), std::chrono::milliseconds(5000));
  asio::write(socket, asio::buffer(request));
  beast::flat_buffer buffer;
  beast::http::response_parser<beast::http::string_body> parser;
  beast::error_code ec;
  beast::http::read_header(socket, buffer, parser, ec);
  http_result r;
  if (ec) return r;
  r.status = parser.get().result_int();
  if (r.status != 101) beast::http::read(socket, buffer, parser, ec);
  for (const auto& f : parser.get()) {
    std::string name(f.name_string());
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers[name] = std::string(f.value());
  }
  r.body = parser.get().body();
  return r;
}

std::optional<std::string> ws_client::read(std::chrono::milliseconds timeout) {
  // An asynchronous read run for at most `timeout`: a blocking read would ignore SO_RCVTIMEO,
  // because Asio waits again when the socket reports it would block.
  buffer_.consume(buffer_.size());
  beast::error_code ec = asio::error::would_block;
  bool done = false;
  ws_.async_read(buffer_, [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  ioc_.restart();
  ioc_.run_for(timeout);
  if (!done) {
    beast::error_code ignored;
    ws_.next_layer().cancel(ignored);
    ioc_.restart();
    ioc_.run();
    return std::nullopt;
  }
  if (ec) {
    // The reason is set once a close frame arrived, even if answering it then failed because
    // the server had already gone.
    if (ws_.reason().code != beast::websocket::close_code::none) close_code_ = ws_.reason().code;
    return std::nullopt;
  }
  return beast::buffers_to_string(buffer_.data());
}

std::optional<json> ws_client::read_json(std::chrono::milliseconds timeout) {
  auto text = read(timeout);
  if (!text) return std::nullopt;
  return json::parse(*text);
}

void ws_client::send(const std::string& text) {
  ws_.text(true);
  ws_.write(asio::buffer(text));
}

}  // namespace marionette::testing
