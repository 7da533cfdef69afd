// Fuzzes the /ws control-message parser: any text is either refused with one of the fixed error
// phrases and a detail, or gives a command; a command written back as a client message parses
// to the same command, and writing that again gives the same text; every reply is valid JSON
// with the fields a client expects.
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

#include "ws/control_message.hpp"
#include "ws/encode.hpp"

using namespace marionette::ws;
using nlohmann::json;

namespace {
void require(bool condition) {
  if (!condition) std::abort();
}
constexpr unsigned all_topics =
    topic_bit(topic::pose) | topic_bit(topic::gesture) | topic_bit(topic::motion) | topic_bit(topic::imu);

json parsed_reply(const std::string& text) {
  const json reply = json::parse(text, nullptr, false);
  require(reply.is_object());
  require(reply.contains("type") && reply["type"].is_string());
  return reply;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const control_parse_result parsed = parse_control_message(text);
  if (const auto* refused = std::get_if<control_refusal>(&parsed)) {
    require(refused->error == "invalid control message" || refused->error == "invalid topics" ||
            refused->error == "unknown control message");
    require(!refused->detail.empty());
    const json reply = parsed_reply(reply_text(*refused));
    require(reply["type"] == "error" && reply["error"] == refused->error &&
            reply["detail"] == refused->detail);
    return 0;
  }
  const auto& command = std::get<control_command>(parsed);
  if (command.kind == control_kind::subscribe) {
    require(command.topics != 0 && (command.topics & ~all_topics) == 0);
  } else {
    require(!command.t.is_structured() && !command.t.is_discarded());
  }
  const std::string written = to_message_text(command);
  const control_parse_result again = parse_control_message(written);
  require(std::holds_alternative<control_command>(again));
  require(std::get<control_command>(again) == command);
  require(to_message_text(std::get<control_command>(again)) == written);
  const json reply = parsed_reply(reply_text(command));
  if (command.kind == control_kind::subscribe) {
    require(reply["type"] == "subscribed" && reply["topics"] == topics_to_string(command.topics));
  } else {
    require(reply["type"] == "pong" && reply["t"] == command.t);
  }
  return 0;
}
