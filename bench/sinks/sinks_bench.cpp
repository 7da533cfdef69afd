// Sink costs: encoding one 19-bone frame (VMC bundle, JSON, binary), and pose messages per second
// through a local mosquitto broker (publish, a subscriber counts) against a baseline of raw UDP
// loopback datagrams carrying the same payloads, in the same process.
#include "sinks/mqtt_client.hpp"
#include "sinks/vmc_frame.hpp"
#include "sinks_test_support.hpp"

#include <benchmark/benchmark.h>
#include <marionette/pose_codec.hpp>
#include <marionette/stream_json.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

namespace {

using namespace marionette::sinks;

// A 19-bone skeleton with the avatar's VRM names and a pose with non-trivial rotations.
struct frame_19 {
  frame_19() {
    static const char* names[] = {"hips",          "spine",         "chest",        "neck",
                                  "head",          "leftUpperArm",  "leftLowerArm", "leftHand",
                                  "rightUpperArm", "rightLowerArm", "rightHand",    "leftUpperLeg",
                                  "leftLowerLeg",  "leftFoot",      "leftToes",     "rightUpperLeg",
                                  "rightLowerLeg", "rightFoot",     "rightToes"};
    static const int parents[] = {-1, 0, 1, 2, 3, 2, 5, 6, 2, 8, 9, 0, 11, 12, 13, 0, 15, 16, 17};
    for (int i = 0; i < 19; ++i) bones.push_back({names[i], parents[i], {0.1 * (i % 3), 0.2, 0.01 * i}});
    skeleton = {19, bones.data()};
    for (int i = 0; i < 19; ++i) {
      const double a = 0.05 * (i + 1);
      rotations.push_back({std::cos(a), std::sin(a) * 0.6, std::sin(a) * 0.8, 0.0});
    }
    frame.t = 12.345;
    frame.seq = 1234;
    frame.skeleton = &skeleton;
    frame.root[1] = 0.95;
    frame.bone_count = 19;
    frame.rotations = reinterpret_cast<const double(*)[4]>(rotations.data());
  }
  std::vector<mar_bone> bones;
  mar_skeleton skeleton{};
  std::vector<std::array<double, 4>> rotations;
  mar_pose_frame frame{};
};

void BM_VmcBundlePerFrame(benchmark::State& state) {
  const frame_19 f;
  std::string out;
  for (auto _ : state) {
    out.clear();
    vmc::encode_frame(f.frame, 1.0f, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["bytes"] = static_cast<double>(out.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VmcBundlePerFrame);

void BM_PoseJsonPerFrame(benchmark::State& state) {
  const frame_19 f;
  std::string out;
  marionette::stream_json::pose_writer writer;
  for (auto _ : state) {
    out.clear();
    writer.put(out, f.frame);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["bytes"] = static_cast<double>(out.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseJsonPerFrame);

void BM_PoseBinaryPerFrame(benchmark::State& state) {
  const frame_19 f;
  std::string out;
  for (auto _ : state) {
    out.clear();
    marionette::mpos::encode(f.frame, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["bytes"] = static_cast<double>(out.size());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PoseBinaryPerFrame);

std::string payload_for(bool binary) {
  const frame_19 f;
  std::string out;
  if (binary)
    marionette::mpos::encode(f.frame, out);
  else
    marionette::stream_json::pose_writer().put(out, f.frame);
  return out;
}

constexpr int window = 256;  // messages in flight at most (sent, not yet counted by the receiver)

// Baseline: the same payloads as UDP datagrams over loopback, a receiver thread counting them,
// with the same in-flight window as the broker run.
void BM_UdpLoopbackBaseline(benchmark::State& state) {
  const std::string payload = payload_for(state.range(0) != 0);
  const int rx = ::socket(AF_INET, SOCK_DGRAM, 0);
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  int big = 8 << 20;
  ::setsockopt(rx, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ::bind(rx, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t len = sizeof addr;
  ::getsockname(rx, reinterpret_cast<sockaddr*>(&addr), &len);
  std::atomic<int64_t> received{0};
  std::atomic<bool> done{false};
  std::thread receiver([&] {
    std::vector<char> buffer(65536);
    timeval tv{0, 100000};
    ::setsockopt(rx, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    while (!done) {
      if (::recv(rx, buffer.data(), buffer.size(), 0) > 0) ++received;
    }
  });
  int64_t sent = 0;
  for (auto _ : state) {
    while (sent - received.load() >= window) std::this_thread::yield();
    ::sendto(tx, payload.data(), payload.size(), 0, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    ++sent;
  }
  while (received.load() < sent) std::this_thread::yield();
  done = true;
  receiver.join();
  ::close(rx);
  ::close(tx);
  state.SetItemsProcessed(sent);
  state.counters["bytes"] = static_cast<double>(payload.size());
}
BENCHMARK(BM_UdpLoopbackBaseline)->Arg(0)->Arg(1)->ArgName("binary")->UseRealTime()->MinTime(2.0);

// Through a local mosquitto: one publisher, one subscriber on the pose topic, QoS 0.
void BM_MqttThroughLocalBroker(benchmark::State& state) {
  const std::string payload = payload_for(state.range(0) != 0);
  testing::broker broker(testing::free_port());
  std::atomic<int64_t> received{0};
  std::atomic<bool> subscribed{false};
  mqtt_settings settings;
  settings.port = broker.port();
  mqtt_callbacks sub_callbacks;
  sub_callbacks.on_message = [&](std::string_view, std::string_view) { ++received; };
  sub_callbacks.on_subscribed = [&] { subscribed = true; };
  mqtt_client subscriber(settings, sub_callbacks);
  subscriber.subscribe("marionette/bench/pose", 0);
  subscriber.start();
  mqtt_client publisher(settings, {});
  publisher.start();
  while (!subscribed || !publisher.connected()) std::this_thread::sleep_for(std::chrono::milliseconds(5));

  int64_t sent = 0, failed = 0;
  for (auto _ : state) {
    while (sent - received.load() >= window) std::this_thread::yield();
    if (publisher.publish("marionette/bench/pose", payload, 0, false) == 0)
      ++sent;
    else
      ++failed;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (received.load() < sent && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
  publisher.stop();
  subscriber.stop();
  state.SetItemsProcessed(received.load());
  state.counters["lost"] = static_cast<double>(sent - received.load());
  state.counters["failed"] = static_cast<double>(failed);
  state.counters["bytes"] = static_cast<double>(payload.size());
}
BENCHMARK(BM_MqttThroughLocalBroker)->Arg(0)->Arg(1)->ArgName("binary")->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
