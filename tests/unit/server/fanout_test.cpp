// The hub's fan-out over real loopback sockets: frames built once and written by the socket's own
// writer must read back as valid WebSocket messages in a Beast client, across every length form,
// with Beast's control frames (pongs, close) in between, and a client that stops reading costs the
// others nothing.
#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "ws/frame.hpp"
#include "ws/hub.hpp"
#include "ws/session.hpp"

namespace fanout_tests {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using namespace marionette;
using nlohmann::json;

// A hub and a one-thread server that upgrades every connection to one of its sessions.
class fanout_server {
 public:
  explicit fanout_server(config::websocket_settings settings = {})
      : hub_("default", settings), acceptor_(ioc_, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0)) {
    accept();
    thread_ = std::thread([this] { ioc_.run(); });
  }
  ~fanout_server() {
    hub_.close_all();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    hub_.stop();
    ioc_.stop();
    thread_.join();
  }
  uint16_t port() const { return acceptor_.local_endpoint().port(); }
  ws::hub& hub() { return hub_; }

  // Waits until `n` clients have joined.
  bool wait_for_clients(uint64_t n) {
    for (int i = 0; i < 500; ++i) {
      if (hub_.stats().clients == n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

 private:
  void accept() {
    acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;
      auto s = std::make_shared<tcp::socket>(std::move(socket));
      auto buffer = std::make_shared<beast::flat_buffer>();
      auto req = std::make_shared<http::request>();
      beast::http::async_read(*s, *buffer, *req, [this, s, buffer, req](beast::error_code ec, std::size_t) {
        if (ec) return;
        const unsigned topics = ws::default_topics | ws::topic_bit(ws::topic::sensor);
        auto session = std::make_shared<ws::session>(std::move(*s), hub_, topics, nullptr);
        session->run(std::move(*req));
      });
      accept();
    });
  }

  asio::io_context ioc_{1};
  ws::hub hub_;
  tcp::acceptor acceptor_;
  std::thread thread_;
};

// A Beast client of the fan-out server, on its own io_context.
class client {
 public:
  client(uint16_t port, const std::string& target = "/ws") : ws_(ioc_) {
    tcp::resolver resolver(ioc_);
    asio::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws_.handshake("127.0.0.1", target);
  }
  std::string read() {
    beast::flat_buffer buffer;
    ws_.read(buffer);
    last_binary_ = ws_.got_binary();
    return beast::buffers_to_string(buffer.data());
  }
  // The next message that is not a skeleton.
  std::string read_past_skeleton() {
    for (;;) {
      std::string m = read();
      if (last_binary_ || m.find("\"skeleton\"") == std::string::npos) return m;
    }
  }
  bool last_binary() const { return last_binary_; }
  websocket::stream<tcp::socket>& stream() { return ws_; }

 private:
  asio::io_context ioc_;
  websocket::stream<tcp::socket> ws_;
  bool last_binary_ = false;
};

std::string text_of(std::size_t n) {
  // A JSON string message of exactly n bytes.
  std::string s = "\"" + std::string(n - 2, 'x') + "\"";
  return s;
}

TEST(Fanout, FramesOfEveryLengthFormReadBackWhole) {
  fanout_server server;
  client c(server.port());
  ASSERT_TRUE(server.wait_for_clients(1));
  for (const std::size_t n : {2, 125, 126, 127, 65535, 65536, 200000}) {
    server.hub().publish(ws::topic::sensor, text_of(n));
    const std::string got = c.read_past_skeleton();
    EXPECT_EQ(got.size(), n) << "payload of " << n << " bytes";
    EXPECT_EQ(got, text_of(n));
    EXPECT_FALSE(c.last_binary());
  }
}

TEST(Fanout, AFrameIsBuiltOnceAndSharedBetweenClients) {
  const ws::frame_bytes a = ws::make_frame("{\"a\":1}", false);
  ASSERT_EQ(a->size(), 2u + 7u);
  EXPECT_EQ(static_cast<unsigned char>((*a)[0]), 0x81);  // FIN, text
  EXPECT_EQ(static_cast<unsigned char>((*a)[1]), 7);     // unmasked, 7 bytes
  const ws::frame_bytes b = ws::make_frame(std::string(300, 'b'), true);
  EXPECT_EQ(static_cast<unsigned char>((*b)[0]), 0x82);  // FIN, binary
  EXPECT_EQ(static_cast<unsigned char>((*b)[1]), 126);
  EXPECT_EQ((static_cast<unsigned char>((*b)[2]) << 8) | static_cast<unsigned char>((*b)[3]), 300);

  fanout_server server;
  client c1(server.port()), c2(server.port()), c3(server.port());
  ASSERT_TRUE(server.wait_for_clients(3));
  const uint64_t encoded = server.hub().stats().messages_encoded;
  server.hub().publish(ws::topic::sensor, "{\"type\":\"sensor\",\"n\":1}");
  for (client* c : {&c1, &c2, &c3}) EXPECT_EQ(c->read_past_skeleton(), "{\"type\":\"sensor\",\"n\":1}");
  EXPECT_EQ(server.hub().stats().messages_encoded - encoded, 1u);
  EXPECT_GE(server.hub().stats().direct_writes, 3u);
}

TEST(Fanout, PingsAndRepliesInterleaveWithStreamFramesWithoutCuttingThem) {
  fanout_server server;
  client c(server.port());
  ASSERT_TRUE(server.wait_for_clients(1));
  int pongs = 0;
  c.stream().control_callback([&](websocket::frame_type kind, beast::string_view) {
    if (kind == websocket::frame_type::pong) ++pongs;
  });
  // Large frames, so that the socket fills and the writer waits while pongs and replies queue.
  std::thread publisher([&] {
    for (int i = 0; i < 200; ++i) server.hub().publish(ws::topic::sensor, text_of(20000 + i));
  });
  int received = 0, replies = 0;
  for (int i = 0; i < 50; ++i) {
    c.stream().ping("p");
    c.stream().write(asio::buffer(std::string(R"({"type":"ping"})")));
  }
  while (received < 200 || replies < 50) {
    const std::string m = c.read();
    if (m.find("\"pong\"") != std::string::npos) {
      ++replies;
      continue;
    }
    if (m.find("\"skeleton\"") != std::string::npos) continue;
    ASSERT_EQ(m, text_of(20000 + received)) << "message " << received;
    ++received;
  }
  publisher.join();
  EXPECT_EQ(pongs, 50);
  EXPECT_EQ(replies, 50);
}

TEST(Fanout, AClientThatStopsReadingCostsTheOthersNothing) {
  config::websocket_settings settings;
  settings.send_buffer = 4096;
  settings.queue_limit = 16;
  fanout_server server(settings);
  client stalled(server.port()), reader(server.port());
  ASSERT_TRUE(server.wait_for_clients(2));
  // The stalled client never reads; the reader gets every message, in order.
  for (int i = 0; i < 300; ++i) {
    server.hub().publish(ws::topic::sensor,
                         json{{"type", "sensor"}, {"i", i}, {"pad", std::string(2000, 'p')}}.dump());
    const json got = json::parse(reader.read_past_skeleton());
    ASSERT_EQ(got["i"], i);
  }
  const auto s = server.hub().stats();
  EXPECT_GT(s.waited_writes + s.queue_dropped, 0u) << "the stalled client's socket never filled";
  EXPECT_GT(s.queue_dropped, 0u) << "the stalled client's queue is bounded";
}

TEST(Fanout, CloseAllSendsGoingAwayAndNothingAfterIt) {
  fanout_server server;
  client c(server.port());
  ASSERT_TRUE(server.wait_for_clients(1));
  server.hub().publish(ws::topic::sensor, "{\"n\":1}");
  EXPECT_EQ(c.read_past_skeleton(), "{\"n\":1}");
  server.hub().close_all();
  beast::flat_buffer buffer;
  beast::error_code ec;
  c.stream().read(buffer, ec);
  EXPECT_EQ(ec, websocket::error::closed);
  EXPECT_EQ(c.stream().reason().code, websocket::close_code::going_away);
}

}  // namespace fanout_tests
