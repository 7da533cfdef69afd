#include "ws/control_message.hpp"

#include <marionette/json_limits.hpp>
#include "ws/encode.hpp"

namespace marionette::ws {

// Named, so these helpers cannot clash with others in a unity batch.
namespace control_parsing {

using nlohmann::json;

// Replacement characters for anything that is not UTF-8: a reply is always valid text.
std::string dump_json(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

control_refusal refusal(std::string error, std::string detail) {
  return {std::move(error), std::move(detail)};
}

control_parse_result parse_subscribe(const json& msg) {
  std::string joined;
  if (const auto it = msg.find("topics"); it != msg.end()) {
    if (!it->is_array()) return refusal("invalid topics", "\"topics\" must be an array of topic names");
    for (const json& name : *it) {
      if (!name.is_string()) return refusal("invalid topics", "\"topics\" must be an array of topic names");
      if (!joined.empty()) joined += ',';
      joined += name.get_ref<const std::string&>();
    }
  }
  control_command c;
  c.kind = control_kind::subscribe;
  std::string error;
  if (!parse_topics(joined, c.topics, error)) return refusal("invalid topics", error);
  return c;
}

control_parse_result parse_ping(const json& msg) {
  control_command c;
  c.kind = control_kind::ping;
  if (const auto it = msg.find("t"); it != msg.end()) {
    // Scalars only: an echoed structure would cost a deep recursion to write back.
    if (it->is_structured())
      return refusal("invalid control message", "\"t\" must be a number, string, boolean or null");
    c.t = *it;
  }
  return c;
}

}  // namespace control_parsing

using control_parsing::dump_json;
using control_parsing::refusal;
using nlohmann::json;

control_parse_result parse_control_message(std::string_view text) {
  const json msg = sdk::parse_json_or_discarded(text);
  if (msg.is_discarded() || !msg.is_object())
    return refusal("invalid control message", "expected a JSON object {\"type\": ...}");
  const auto type = msg.find("type");
  if (type == msg.end() || !type->is_string())
    return refusal("invalid control message", "expected {\"type\": ...} with a string type");
  const std::string& name = type->get_ref<const std::string&>();
  if (name == "ping") return control_parsing::parse_ping(msg);
  if (name == "subscribe") return control_parsing::parse_subscribe(msg);
  return refusal("unknown control message", name.empty()
                                                ? std::string("an empty type (known: ping, subscribe)")
                                                : dump_json(name) + " (known: ping, subscribe)");
}

std::string to_message_text(const control_command& c) {
  if (c.kind == control_kind::ping) return dump_json({{"type", "ping"}, {"t", c.t}});
  json names = json::array();
  const std::string joined = topics_to_string(c.topics);
  for (size_t start = 0; start < joined.size();) {
    const size_t comma = std::min(joined.find(',', start), joined.size());
    names.push_back(joined.substr(start, comma - start));
    start = comma + 1;
  }
  return dump_json({{"type", "subscribe"}, {"topics", names}});
}

std::string reply_text(const control_command& c) {
  if (c.kind == control_kind::ping) return dump_json({{"type", "pong"}, {"t", c.t}});
  return dump_json({{"type", "subscribed"}, {"topics", topics_to_string(c.topics)}});
}

std::string reply_text(const control_refusal& r) {
  return dump_json({{"type", "error"}, {"error", r.error}, {"detail", r.detail}});
}

}  // namespace marionette::ws
