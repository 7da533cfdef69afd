# Sensor set-up checks: watches a sensor stage's raw samples and reports, in plain words, whether
# rate, units, axes and magnetometer look right. Pure computation, no I/O.
add_library(marionette_sensor_check STATIC sensor_monitor.cpp)
add_library(marionette::sensor_check ALIAS marionette_sensor_check)
# Included as "sensor_check/sensor_monitor.hpp".
target_include_directories(marionette_sensor_check PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_sensor_check PUBLIC
  marionette::api Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)
