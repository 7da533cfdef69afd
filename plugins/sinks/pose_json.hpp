// JSON payloads of sink.mqtt, in the shape of the /ws stream messages (docs/api.md): poses as
// {"type":"pose","seq","t","root","q":{bone:[x,y,z,w]}} and gestures as {"type":"gesture",...}.
// Unknown numbers are null. Pure functions; thread-safe.
#pragma once

#include <marionette/plugin.h>

#include <string>
#include <string_view>

namespace marionette::sinks {

// Appends the pose message to out (positions and rotations with 6 significant digits).
void encode_pose_json(const mar_pose_frame& frame, std::string& out);
// Appends the gesture message to out.
void encode_gesture_json(const mar_gesture_event& event, std::string& out);
// "start", "end", "partial", "recognized", "rejected".
std::string_view gesture_event_name(mar_gesture_kind kind);

}  // namespace marionette::sinks
