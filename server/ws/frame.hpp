// A server-to-client WebSocket frame (RFC 6455, 5.2): unmasked, so its bytes are the same for
// every client of a message and are built once, not once per client.
#pragma once

#include <string>
#include <string_view>

#include "ws/client_socket.hpp"

namespace marionette::ws {

// One final frame holding `payload`: a text frame (UTF-8 JSON) or a binary one (MPOS poses).
frame_bytes make_frame(std::string_view payload, bool binary);

}  // namespace marionette::ws
