#include <iostream>

#include "cli/commands.hpp"
#include "sensor/simulate.hpp"

namespace marionette::cli {

void add_sensor_tools(CLI::App& app, tool_list& tools) {
  auto options = std::make_shared<sensor::simulate_options>();
  auto* c =
      app.add_subcommand("simulate", "Play a recording or a scripted synthetic gesture into a sensor port");
  c->add_option("--connect", options->connect, "HOST:PORT of a sensor.tcp stage that listens");
  c->add_option("--udp", options->udp, "HOST:PORT to send datagrams to instead");
  c->add_option("--format", options->format, "csv, json or binary")
      ->check(CLI::IsMember({"csv", "json", "binary"}))
      ->capture_default_str();
  c->add_option("--rate", options->rate, "Samples per second of a script")->capture_default_str();
  c->add_option("--replay", options->replay, "A recording to play in real time");
  c->add_option("--script", options->script,
                "A synthetic gesture (punch, kick, circle, idle) or calibration motion (still, turn, tumble, "
                "six-pose)");
  c->add_option("--duration", options->duration, "Seconds to play (0 = one pass)");
  c->add_flag("--loop", options->loop, "Repeat until stopped");
  c->add_option("--speed", options->speed,
                "Playback factor (4 = four times real time; sample times unchanged)")
      ->capture_default_str();
  // The script's sensor distortions, parsed (and refused with a message) by run_simulate.
  c->add_option("--mag-offset", options->mag_offset, "Magnetometer hard iron X,Y,Z, uT");
  c->add_option("--mag-matrix", options->mag_matrix,
                "Magnetometer soft iron a,b,c,d,e,f,g,h,i, row-major: raw = D field + offset");
  c->add_option("--accel-offset", options->accel_offset, "Accelerometer offset X,Y,Z, m/s^2");
  c->add_option("--accel-scale", options->accel_scale, "Accelerometer per-axis scale X,Y,Z");
  c->add_option("--gyro-bias", options->gyro_bias, "Gyro bias X,Y,Z, rad/s");
  tools.push_back({c, [options] { return sensor::run_simulate(*options, std::cout, std::cerr); }});
}

}  // namespace marionette::cli
