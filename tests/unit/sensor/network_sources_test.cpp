// sensor.tcp and sensor.udp over real loopback sockets.
#include "sensor/binary_codec.hpp"
#include "sensor/tcp_source.hpp"
#include "sensor/udp_source.hpp"
#include "temp_dir.hpp"
#include "test_host.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/write.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

namespace marionette::sensor {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;
using asio::ip::udp;
using testing::stage_handle;
using testing::test_host;

std::string csv_lines(int first, int count) {
  std::string text;
  for (int i = first; i < first + count; ++i)
    text += std::to_string(i * 0.01) + ",0.1,0.2,0.3,0,0,9.8,20,0,-40," + std::to_string(i % 2) + "\n";
  return text;
}

tcp::socket connect_to(asio::io_context& io, uint16_t port) {
  tcp::socket socket(io);
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  return socket;
}

TEST(SensorTcp, ListenReceivesSamplesAndCountsGarbage) {
  test_host host;
  stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}});
  ASSERT_TRUE(stage.created()) << stage.error().message;
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  const uint16_t port = stage.object<tcp_source>().local_port();
  ASSERT_NE(port, 0);
  EXPECT_EQ(host.gauge("connected"), 0.0);

  asio::io_context io;
  tcp::socket client = connect_to(io, port);
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));
  const std::string text = csv_lines(1, 50) + "garbage\n1,2\n" + std::string(5000, 'x') + "\n" +
                           csv_lines(51, 50) + "0.001,0,0,0,0,0,9.8\n" + "0.6,nan,0,0,0,0,9.8\n";
  // In small pieces, so lines span reads.
  for (std::size_t i = 0; i < text.size(); i += 333) asio::write(client, asio::buffer(text.substr(i, 333)));
  ASSERT_TRUE(host.wait_for([&] { return host.counter("dropped", "not_finite") == 1; }));
  const auto samples = host.samples();
  ASSERT_EQ(samples.size(), 100u);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].seq, i);
    EXPECT_DOUBLE_EQ(samples[i].t, (i + 1) * 0.01);
  }
  EXPECT_EQ(samples[0].pressed, 1u);
  EXPECT_EQ(samples[1].released, 1u);
  EXPECT_EQ(host.counter("dropped", "malformed"), 2u);
  EXPECT_EQ(host.counter("dropped", "overlong_line"), 1u);
  EXPECT_EQ(host.counter("dropped", "time_backwards"), 1u);
  EXPECT_EQ(host.counter("connections"), 1u);

  client.close();
  EXPECT_TRUE(host.wait_for([&] { return host.gauge("connected") == 0.0; }));
}

TEST(SensorTcp, ANewConnectionReplacesASilentOneWithFreshState) {
  test_host host;
  stage_handle stage(host, "sensor.tcp",
                     {{"listen", "127.0.0.1:0"}, {"format", "json"}, {"replace_silent_s", 0.05}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  const uint16_t port = stage.object<tcp_source>().local_port();
  asio::io_context io;
  tcp::socket first = connect_to(io, port);
  asio::write(first,
              asio::buffer(std::string(R"({"t":5,"gyro":[0,0,0],"accel":[0,0,9.8],"buttons":1})") + "\n"));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // it went quiet: the sensor rebooted
  tcp::socket second = connect_to(io, port);                    // ... and its clock starts again
  ASSERT_TRUE(host.wait_for([&] { return host.counter("connections") == 2; }));
  asio::write(second,
              asio::buffer(std::string(R"({"t":0.5,"gyro":[0,0,0],"accel":[0,0,9.8],"buttons":1})") + "\n"));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 2; }));
  const auto samples = host.samples();
  EXPECT_EQ(samples[1].t, 0.5);       // not time_backwards: a new source
  EXPECT_EQ(samples[1].pressed, 1u);  // edges start again from released
  EXPECT_EQ(host.counter("dropped", "time_backwards"), 0u);
  EXPECT_EQ(host.counter("connections_refused"), 0u);
  EXPECT_EQ(host.gauge("connected"), 1.0);
}

TEST(SensorTcp, ASecondConnectionNeverDisplacesAStreamingSensor) {
  test_host host;
  stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  const uint16_t port = stage.object<tcp_source>().local_port();
  asio::io_context io;
  tcp::socket sensor = connect_to(io, port);
  asio::write(sensor, asio::buffer(csv_lines(1, 10)));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 10; }));
  tcp::socket stranger = connect_to(io, port);
  ASSERT_TRUE(host.wait_for([&] { return host.counter("connections_refused") == 1; }));
  // The stranger's bytes go nowhere; the sensor goes on as before.
  boost::system::error_code ignored;
  asio::write(stranger, asio::buffer(csv_lines(100, 5)), ignored);
  asio::write(sensor, asio::buffer(csv_lines(11, 10)));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 20; }));
  const auto samples = host.samples();
  EXPECT_DOUBLE_EQ(samples.back().t, 0.20);
  EXPECT_EQ(host.counter("connections"), 1u);
  char byte;
  stranger.read_some(asio::buffer(&byte, 1), ignored);
  // Closed by the stage: an orderly close, or a reset since it left the stranger's bytes unread.
  EXPECT_TRUE(ignored == asio::error::eof || ignored == asio::error::connection_reset) << ignored.message();
}

TEST(SensorTcp, AnHttpRequestIsClosedAndCountedNotReadAsSamples) {
  test_host host;
  stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  const uint16_t port = stage.object<tcp_source>().local_port();
  asio::io_context io;
  {
    // What a web page's fetch("http://127.0.0.1:9000/", {method: "POST", body}) sends, the
    // request line arriving in two pieces.
    tcp::socket page = connect_to(io, port);
    asio::write(page, asio::buffer(std::string("PO")));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    asio::write(page, asio::buffer("ST / HTTP/1.1\r\nHost: 127.0.0.1:9000\r\nContent-Type: text/plain\r\n"
                                   "Content-Length: 200\r\n\r\n" +
                                   csv_lines(1, 5)));
    ASSERT_TRUE(host.wait_for([&] { return host.counter("dropped", "http_request") == 1; }));
    boost::system::error_code ec;
    char byte;
    page.read_some(asio::buffer(&byte, 1), ec);
    EXPECT_TRUE(ec == asio::error::eof || ec == asio::error::connection_reset) << ec.message();
  }
  EXPECT_EQ(host.sample_count(), 0u);
  // A sensor whose stream begins with a header line is not mistaken for one.
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 0.0; }));
  tcp::socket sensor = connect_to(io, port);
  asio::write(sensor, asio::buffer("t,gx,gy,gz,ax,ay,az,mx,my,mz,buttons\n" + csv_lines(1, 3)));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 3; }));
  EXPECT_EQ(host.counter("dropped", "http_request"), 1u);
}

TEST(SensorTcp, ConnectReconnectsWithBackoff) {
  asio::io_context io;
  tcp::acceptor acceptor(io);
  acceptor.open(tcp::v4());
  acceptor.bind(tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));  // bound, not listening: refused
  const uint16_t port = acceptor.local_endpoint().port();

  test_host host;
  stage_handle stage(host, "sensor.tcp",
                     {{"connect", "127.0.0.1:" + std::to_string(port)},
                      {"reconnect_min_s", 0.02},
                      {"reconnect_max_s", 0.1},
                      {"format", "binary"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  ASSERT_TRUE(host.wait_for([&] { return host.counter("connect_failures") >= 2; }));
  EXPECT_EQ(host.gauge("connected"), 0.0);

  acceptor.listen();
  auto serve = [&](int first, int count) {
    tcp::socket peer = acceptor.accept();
    std::string frames;
    for (int i = first; i < first + count; ++i) {
      mar_imu_sample s{};
      s.t = i * 0.01;
      s.seq = static_cast<uint64_t>(i);
      s.accel[2] = 9.8;
      s.mag[0] = s.mag[1] = s.mag[2] = NAN;
      s.temperature = NAN;
      encode_binary_frame(s, frames);
    }
    asio::write(peer, asio::buffer(frames));
    // Close once everything was read, as a sensor that goes away.
    ASSERT_TRUE(
        host.wait_for([&] { return host.sample_count() == static_cast<std::size_t>(first + count); }));
    peer.close();
  };
  serve(0, 20);
  serve(20, 20);  // the stage reconnected by itself
  EXPECT_EQ(host.counter("connections"), 2u);
  const auto samples = host.samples();
  ASSERT_EQ(samples.size(), 40u);
  for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].seq, i);
}

TEST(SensorTcp, SilentConnectionIsClosedAfterTheTimeout) {
  test_host host;
  stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}, {"timeout_s", 0.2}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  asio::io_context io;
  tcp::socket client = connect_to(io, stage.object<tcp_source>().local_port());
  ASSERT_TRUE(host.wait_for([&] { return host.gauge("connected") == 1.0; }));
  asio::write(client, asio::buffer(csv_lines(1, 3)));
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 3; }));
  // Then silence: the stage counts one timeout and reports itself disconnected.
  ASSERT_TRUE(host.wait_for([&] { return host.counter("timeouts") == 1 && host.gauge("connected") == 0.0; }));
  char byte;
  boost::system::error_code ec;
  client.read_some(asio::buffer(&byte, 1), ec);  // the stage closed its end
  EXPECT_EQ(ec, asio::error::eof);
}

// A sensor that keeps sending for many times timeout_s stays connected: the timeout counts from
// the last bytes received, not from the connection's start.
TEST(SensorTcp, StreamingConnectionOutlivesTheTimeout) {
  test_host host;
  stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}, {"timeout_s", 0.5}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  asio::io_context io;
  tcp::socket client = connect_to(io, stage.object<tcp_source>().local_port());
  constexpr int lines = 40;
  for (int i = 1; i <= lines; ++i) {  // 2 s of data, a line every 50 ms
    asio::write(client, asio::buffer(csv_lines(i, 1)));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == lines; }));
  EXPECT_EQ(host.counter("timeouts"), 0u);
  EXPECT_EQ(host.counter("connections"), 1u);
  EXPECT_EQ(host.gauge("connected"), 1.0);
  // Once the sensor falls silent, the timeout still closes the connection.
  ASSERT_TRUE(host.wait_for([&] { return host.counter("timeouts") == 1 && host.gauge("connected") == 0.0; }));
}

TEST(SensorTcp, BadParamsNameTheField) {
  test_host host;
  {
    stage_handle stage(host, "sensor.tcp", nlohmann::json::object());
    EXPECT_FALSE(stage.created());
    EXPECT_EQ(stage.error().code, MAR_BAD_PARAMS);
    EXPECT_STREQ(stage.error().message, "listen: give exactly one of \"listen\" or \"connect\"");
  }
  {
    stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:99999"}});
    EXPECT_STREQ(stage.error().message, "listen: port \"99999\" is not a number from 0 to 65535");
  }
  {
    stage_handle stage(host, "sensor.tcp", {{"listen", "127.0.0.1:0"}, {"format", "xml"}});
    EXPECT_STREQ(stage.error().message, "format: unknown format \"xml\" (expected csv, json or binary)");
  }
}

TEST(SensorTcp, PortInUseFailsStart) {
  asio::io_context io;
  tcp::acceptor taken(io, tcp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  test_host host;
  stage_handle stage(host, "sensor.tcp",
                     {{"listen", "127.0.0.1:" + std::to_string(taken.local_endpoint().port())}});
  ASSERT_TRUE(stage.created());
  EXPECT_EQ(stage.start(), MAR_ERROR);
  EXPECT_NE(std::string(stage.error().message).find("in use"), std::string::npos) << stage.error().message;
}

TEST(SensorUdp, DatagramsOfLines) {
  test_host host;
  stage_handle stage(host, "sensor.udp", {{"listen", "127.0.0.1:0"}, {"timeout_s", 0.2}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  const uint16_t port = stage.object<udp_source>().local_port();
  asio::io_context io;
  udp::socket sender(io, udp::endpoint(udp::v4(), 0));
  const udp::endpoint target(asio::ip::make_address("127.0.0.1"), port);
  for (int i = 1; i <= 30; ++i) {
    // The last line of a datagram needs no newline; one datagram holds two lines.
    std::string d = csv_lines(2 * i, 1) + csv_lines(2 * i + 1, 1);
    d.pop_back();
    sender.send_to(asio::buffer(d), target);
    if (i == 10) sender.send_to(asio::buffer(std::string("\x01\x02 noise")), target);
  }
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == 60; }));
  EXPECT_EQ(host.gauge("connected"), 1.0);
  EXPECT_EQ(host.counter("dropped", "malformed"), 1u);
  const auto samples = host.samples();
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_GT(samples[i].t, samples[i - 1].t);
  EXPECT_TRUE(host.wait_for([&] { return host.gauge("connected") == 0.0; }));  // quiet for timeout_s
}

TEST(SensorUdp, PortInUseFailsStart) {
  asio::io_context io;
  udp::socket taken(io, udp::endpoint(asio::ip::make_address("127.0.0.1"), 0));
  test_host host;
  stage_handle stage(host, "sensor.udp",
                     {{"listen", "127.0.0.1:" + std::to_string(taken.local_endpoint().port())}});
  ASSERT_TRUE(stage.created());
  EXPECT_EQ(stage.start(), MAR_ERROR);
  EXPECT_NE(std::string(stage.error().message).find("in use"), std::string::npos) << stage.error().message;
}

TEST(SensorUdp, BinaryFramesWithSequenceGaps) {
  test_host host;
  stage_handle stage(host, "sensor.udp", {{"listen", "127.0.0.1:0"}, {"format", "binary"}});
  ASSERT_EQ(stage.start(), MAR_OK) << stage.error().message;
  asio::io_context io;
  udp::socket sender(io, udp::endpoint(udp::v4(), 0));
  const udp::endpoint target(asio::ip::make_address("127.0.0.1"), stage.object<udp_source>().local_port());
  int sent = 0;
  for (int i = 0; i < 40; ++i) {
    if (i % 10 == 5) continue;  // a lost datagram
    mar_imu_sample s{};
    s.t = i * 0.01;
    s.seq = static_cast<uint64_t>(i);
    s.accel[2] = 9.8;
    s.temperature = NAN;
    std::string frame;
    encode_binary_frame(s, frame);
    sender.send_to(asio::buffer(frame), target);
    ++sent;
  }
  ASSERT_TRUE(host.wait_for([&] { return host.sample_count() == static_cast<std::size_t>(sent); }));
  EXPECT_EQ(host.counter("sequence_gaps"), 4u);
  EXPECT_EQ(host.counter("sequence_missing"), 4u);
}

}  // namespace
}  // namespace marionette::sensor
