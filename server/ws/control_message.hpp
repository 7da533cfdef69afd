// The control messages a /ws client may send (docs/api.md), parsed apart from the session so the
// parser can be unit-tested and fuzzed: {"type":"ping","t":T} (T a number, string, boolean or
// null, echoed back in the pong) and {"type":"subscribe","topics":["pose","gesture"]}. Any other
// text is refused with an error and a detail that say what was wrong. Unknown fields are ignored.
// Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <variant>

namespace marionette::ws {

enum class control_kind { ping, subscribe };

// One well-formed control message.
struct control_command {
  control_kind kind = control_kind::ping;
  nlohmann::json t;     // ping: the client's value, echoed (null when it sent none)
  unsigned topics = 0;  // subscribe: the new topic set, never empty
  bool operator==(const control_command& o) const {
    return kind == o.kind && (kind == control_kind::ping ? t == o.t : topics == o.topics);
  }
};

// Why a message was refused: `error` is one of the fixed phrases below, `detail` says more.
struct control_refusal {
  std::string error;   // "invalid control message" | "invalid topics" | "unknown control message"
  std::string detail;  // never empty
  bool operator==(const control_refusal& o) const = default;
};

using control_parse_result = std::variant<control_command, control_refusal>;

control_parse_result parse_control_message(std::string_view text);

// The command as a client would send it; parse_control_message() gives it back unchanged.
std::string to_message_text(const control_command& c);
// The server's answers: {"type":"pong","t":T}, {"type":"subscribed","topics":"a,b"}, and
// {"type":"error","error":...,"detail":...}.
std::string reply_text(const control_command& c);
std::string reply_text(const control_refusal& r);

}  // namespace marionette::ws
