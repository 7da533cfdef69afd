#include "ws/control_message.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "ws/encode.hpp"

// Inside a named namespace, so the helpers stay out of the other test files of a unity batch.
namespace control_message_tests {

using marionette::ws::control_command;
using marionette::ws::control_kind;
using marionette::ws::control_refusal;
using marionette::ws::parse_control_message;
using marionette::ws::reply_text;
using marionette::ws::to_message_text;
using marionette::ws::topic;
using marionette::ws::topic_bit;
using nlohmann::json;

control_command command_of(std::string_view text) {
  auto parsed = parse_control_message(text);
  EXPECT_TRUE(std::holds_alternative<control_command>(parsed)) << text;
  return std::holds_alternative<control_command>(parsed) ? std::get<control_command>(parsed)
                                                         : control_command{};
}

control_refusal refusal_of(std::string_view text) {
  auto parsed = parse_control_message(text);
  EXPECT_TRUE(std::holds_alternative<control_refusal>(parsed)) << text;
  return std::holds_alternative<control_refusal>(parsed) ? std::get<control_refusal>(parsed)
                                                         : control_refusal{};
}

TEST(ControlMessage, PingEchoesItsTime) {
  const control_command c = command_of(R"({"type":"ping","t":1.5})");
  EXPECT_EQ(c.kind, control_kind::ping);
  EXPECT_EQ(c.t, json(1.5));
  EXPECT_EQ(json::parse(reply_text(c)), json::parse(R"({"type":"pong","t":1.5})"));
  // Without t the pong carries null; a string or boolean comes back as it was.
  EXPECT_EQ(json::parse(reply_text(command_of(R"({"type":"ping"})"))),
            json::parse(R"({"type":"pong","t":null})"));
  EXPECT_EQ(command_of(R"({"type":"ping","t":"a"})").t, json("a"));
  EXPECT_EQ(command_of(R"({"type":"ping","t":true})").t, json(true));
}

TEST(ControlMessage, PingRefusesAStructuredTime) {
  const control_refusal r = refusal_of(R"({"type":"ping","t":[1,2]})");
  EXPECT_EQ(r.error, "invalid control message");
  EXPECT_EQ(r.detail, "\"t\" must be a number, string, boolean or null");
  EXPECT_EQ(refusal_of(R"({"type":"ping","t":{"a":1}})"), r);
}

TEST(ControlMessage, SubscribeGivesTheTopicSet) {
  const control_command c = command_of(R"({"type":"subscribe","topics":["gesture","motion"]})");
  EXPECT_EQ(c.kind, control_kind::subscribe);
  EXPECT_EQ(c.topics, topic_bit(topic::gesture) | topic_bit(topic::motion));
  EXPECT_EQ(json::parse(reply_text(c)), json::parse(R"({"type":"subscribed","topics":"gesture,motion"})"));
  // Unknown fields are ignored; repeated names count once.
  EXPECT_EQ(command_of(R"({"topics":["imu","imu"],"type":"subscribe","x":1})").topics, topic_bit(topic::imu));
}

TEST(ControlMessage, SubscribeRefusalsSayWhy) {
  EXPECT_EQ(refusal_of(R"({"type":"subscribe","topics":["video"]})"),
            (control_refusal{"invalid topics",
                             "unknown topic \"video\" (known: pose, gesture, motion, imu, sensor)"}));
  EXPECT_EQ(refusal_of(R"({"type":"subscribe","topics":[]})"),
            (control_refusal{"invalid topics", "no topic given"}));
  EXPECT_EQ(refusal_of(R"({"type":"subscribe"})"), (control_refusal{"invalid topics", "no topic given"}));
  const control_refusal not_names{"invalid topics", "\"topics\" must be an array of topic names"};
  EXPECT_EQ(refusal_of(R"({"type":"subscribe","topics":"pose"})"), not_names);
  EXPECT_EQ(refusal_of(R"({"type":"subscribe","topics":["pose",3]})"), not_names);
}

TEST(ControlMessage, OtherTextIsRefusedWithAReason) {
  const control_refusal not_object{"invalid control message", "expected a JSON object {\"type\": ...}"};
  EXPECT_EQ(refusal_of("not json"), not_object);
  EXPECT_EQ(refusal_of("[1]"), not_object);
  EXPECT_EQ(refusal_of(""), not_object);
  const control_refusal no_type{"invalid control message", "expected {\"type\": ...} with a string type"};
  EXPECT_EQ(refusal_of("{}"), no_type);
  EXPECT_EQ(refusal_of(R"({"type":1})"), no_type);
  EXPECT_EQ(refusal_of(R"({"type":"dance"})"),
            (control_refusal{"unknown control message", "\"dance\" (known: ping, subscribe)"}));
  EXPECT_EQ(refusal_of(R"({"type":""})"),
            (control_refusal{"unknown control message", "an empty type (known: ping, subscribe)"}));
  EXPECT_EQ(json::parse(reply_text(not_object)),
            (json{{"type", "error"}, {"error", not_object.error}, {"detail", not_object.detail}}));
}

TEST(ControlMessage, WrittenBackItParsesToTheSameCommand) {
  for (const char* text : {R"({"type":"ping","t":-0.125})", R"({"type":"ping","t":"x\u00e9"})",
                           R"({"type":"ping","t":18446744073709551615})", R"({"type":"ping"})",
                           R"({"type":"subscribe","topics":["imu","pose"]})",
                           R"({"type":"subscribe","topics":["pose,gesture,motion,imu"]})"}) {
    const control_command c = command_of(text);
    const std::string written = to_message_text(c);
    EXPECT_EQ(command_of(written), c) << text << " -> " << written;
    EXPECT_EQ(to_message_text(command_of(written)), written);
  }
  EXPECT_EQ(to_message_text(command_of(R"({"type":"subscribe","topics":["imu","pose"]})")),
            R"({"topics":["pose","imu"],"type":"subscribe"})");
}

}  // namespace control_message_tests
