# Sensor stages (sensor.tcp, sensor.udp, sensor.serial, sensor.replay), the wire formats, the
# recorder and the simulator.

# The wire formats alone (parsers, writers, checks): no I/O, no Boost; the fuzz targets and the
# benchmark link just this.
add_library(marionette_sensor_formats STATIC
  sample_checker.cpp
  sample_parser.cpp
  csv_parser.cpp
  json_parser.cpp
  crc16.cpp
  binary_codec.cpp
  sample_writer.cpp)
add_library(marionette::sensor_formats ALIAS marionette_sensor_formats)
# Headers are included as "sensor/<name>.hpp".
target_include_directories(marionette_sensor_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_sensor_formats PUBLIC marionette::api fmt::fmt nlohmann_json::nlohmann_json)

# Everything else: the stages and their transports, the recorder, the simulator.
add_library(marionette_sensor_core STATIC
  recorder.cpp
  source_stage.cpp
  tcp_source.cpp
  udp_source.cpp
  serial_source.cpp
  replay_source.cpp
  gesture_trajectory.cpp
  calibration_trajectory.cpp
  synthetic_imu.cpp
  simulate.cpp
  plugin.cpp)
add_library(marionette::sensor_core ALIAS marionette_sensor_core)
target_link_libraries(marionette_sensor_core PUBLIC
  marionette::sensor_formats Boost::headers Eigen3::Eigen Threads::Threads)

marionette_add_plugin(marionette_sensor SOURCES module.cpp LIBS marionette::sensor_core)
# The module exports only its entry symbol; keep the static code it links hidden too.
set_target_properties(marionette_sensor_formats marionette_sensor_core PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
