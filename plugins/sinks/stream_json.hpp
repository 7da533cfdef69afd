// The NDJSON lines of sink.recorder for sensor samples and fused motion: the /ws `imu` and
// `motion` messages (docs/api.md) with every number at full precision (the shortest text that
// reads back to the same double), so a recording keeps what the pipeline produced. Unknown
// numbers are null. Pure functions; thread-safe.
#pragma once

#include <marionette/plugin.h>

#include <string>

namespace marionette::sinks {

// Appends {"type":"imu","t","seq","gyro","accel","mag","temperature","buttons"} to out.
void encode_imu_line(const mar_imu_sample& sample, std::string& out);
// Appends {"type":"motion","t","q":[x,y,z,w],"euler","linear_accel","gyro","accel","gyro_bias",
// "buttons","rest","mag_disturbed"} to out.
void encode_motion_line(const mar_motion_sample& motion, std::string& out);

}  // namespace marionette::sinks
