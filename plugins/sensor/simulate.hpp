// `marionette simulate`: plays a recording or a scripted synthetic gesture into a sensor port
// over TCP or UDP, in real time. The daemon's CLI calls run_simulate().
#pragma once

#include "sensor/synthetic_imu.hpp"

#include <ostream>
#include <string>
#include <vector>

namespace marionette::sensor {

struct simulate_options {
  std::string connect;         // HOST:PORT of a sensor.tcp stage listening (or "" with udp)
  std::string format = "csv";  // csv | json | binary
  double rate = 100;           // samples per second of a script, Hz
  std::string replay;          // a recording to play (csv, BROAD csv, json lines, binary)
  std::string script;          // punch | kick | circle | idle | still | turn | tumble | six-pose
  double duration = 0;         // s; 0 = one pass of the recording or one cycle of the script
  bool loop = false;           // repeat until killed (or until duration, when > 0)
  double speed = 1;            // playback factor: 4 sends 4 s of samples per second (their times unchanged)
  std::string udp;             // HOST:PORT to send datagrams to instead of connecting
  // Distortions of a script's synthetic sensor, as comma-separated numbers ("" keeps the default):
  std::string mag_offset;    // X,Y,Z: hard iron, uT
  std::string mag_matrix;    // a,b,c,d,e,f,g,h,i: soft iron D, row-major (raw = D B + offset)
  std::string accel_offset;  // X,Y,Z: m/s^2
  std::string accel_scale;   // X,Y,Z: per-axis gain
  std::string gyro_bias;     // X,Y,Z: rad/s
};

// Every name --script takes: the gesture scripts, then the calibration ones.
const std::vector<std::string>& simulate_scripts();

// The synthetic sensor the options describe. Throws std::invalid_argument naming the option when a
// list is malformed (not the right count of finite numbers, a scale <= 0, a singular matrix).
synthetic_imu_settings simulated_sensor(const simulate_options& options);

// Returns 0 on success, 2 on bad options (a message on err), 1 when the connection fails or
// breaks. Prints one summary line on out. Blocks for the time it plays.
int run_simulate(const simulate_options& options, std::ostream& out, std::ostream& err);

}  // namespace marionette::sensor
