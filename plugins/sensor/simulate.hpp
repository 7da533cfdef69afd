// `marionette simulate`: plays a recording or a scripted synthetic gesture into a sensor port
// over TCP or UDP, in real time. The daemon's CLI calls run_simulate().
#pragma once

#include <ostream>
#include <string>

namespace marionette::sensor {

struct simulate_options {
  std::string connect;         // HOST:PORT of a sensor.tcp stage listening (or "" with udp)
  std::string format = "csv";  // csv | json | binary
  double rate = 100;           // samples per second of a script, Hz
  std::string replay;          // a recording to play (csv, BROAD csv, json lines, binary)
  std::string script;          // punch | kick | circle | idle
  double duration = 0;         // s; 0 = one pass of the recording or one cycle of the script
  bool loop = false;           // repeat until killed (or until duration, when > 0)
  std::string udp;             // HOST:PORT to send datagrams to instead of connecting
};

// Returns 0 on success, 2 on bad options (a message on err), 1 when the connection fails or
// breaks. Prints one summary line on out. Blocks for the time it plays.
int run_simulate(const simulate_options& options, std::ostream& out, std::ostream& err);

}  // namespace marionette::sensor
