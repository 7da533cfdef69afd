# Sensor stages (sensor.tcp, sensor.udp, sensor.serial, sensor.replay), the wire formats, the
# recorder and the simulator.
add_library(marionette_sensor_core STATIC
  sample_checker.cpp
  sample_parser.cpp
  csv_parser.cpp
  json_parser.cpp
  crc16.cpp
  binary_codec.cpp
  sample_writer.cpp
  recorder.cpp
  source_stage.cpp
  tcp_source.cpp
  udp_source.cpp
  serial_source.cpp
  replay_source.cpp
  gesture_trajectory.cpp
  synthetic_imu.cpp
  simulate.cpp
  plugin.cpp)
add_library(marionette::sensor_core ALIAS marionette_sensor_core)
# Headers are included as "sensor/<name>.hpp".
target_include_directories(marionette_sensor_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_sensor_core PUBLIC
  marionette::api Boost::headers Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)

marionette_add_plugin(marionette_sensor SOURCES module.cpp LIBS marionette::sensor_core)
