// Writes samples in the wire formats (the recorder and the simulator use it). Free functions,
// no state: thread-safe.
#pragma once

#include "sensor/sample_parser.hpp"

#include <string>

namespace marionette::sensor {

// The header line the csv writer puts first: t,seq,gx,gy,gz,ax,ay,az,mx,my,mz,buttons,temp_c
// (SI units, so no suffixes but temp_c). Ends with '\n'.
const char* csv_record_header() noexcept;

// Appends one line (with '\n') in the csv_record_header layout. Numbers are written in their
// shortest form that reads back to the same double, so a replay is sample for sample; an absent
// magnetometer or temperature is written as an empty cell.
void append_csv_line(const mar_imu_sample& sample, std::string& out);

// Appends one json line (with '\n'): {"t":..,"seq":..,"gyro":[..],"accel":[..],"mag":[..]|null,
// "buttons":..,"temp":..} (temp only when present).
void append_json_line(const mar_imu_sample& sample, std::string& out);

// Appends sample in format; csv uses the csv_record_header layout (send the header first).
void append_sample(wire_format format, const mar_imu_sample& sample, std::string& out);

}  // namespace marionette::sensor
