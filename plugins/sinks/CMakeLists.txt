# Output stages: sink.vmc (VMC over OSC/UDP), sink.mqtt and sensor.mqtt (libmosquitto), sink.recorder
# (pose recordings, BVH export through the synthesizer's BVH writer).

find_package(PkgConfig REQUIRED)
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)

# The encoders alone (OSC, VMC frames; the JSON payloads and the binary pose layout are the SDK's
# marionette/stream_json.hpp and pose_codec.hpp): no I/O; the fuzz targets and the
# benchmark's encode kernels link just this.
add_library(marionette_sinks_formats STATIC
  osc.cpp
  vmc_frame.cpp
)
add_library(marionette::sinks_formats ALIAS marionette_sinks_formats)
# Headers are included as "sinks/<name>.hpp".
target_include_directories(marionette_sinks_formats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(marionette_sinks_formats PUBLIC marionette::api fmt::fmt nlohmann_json::nlohmann_json)

add_library(marionette_sinks_core STATIC
  vmc_sink.cpp
  mqtt_client.cpp
  mqtt_params.cpp
  mqtt_sink.cpp
  mqtt_source.cpp
  pose_recording.cpp
  pose_bvh.cpp
  recorder_sink.cpp
  pose_replay_source.cpp
  plugin.cpp)
add_library(marionette::sinks_core ALIAS marionette_sinks_core)
target_link_libraries(marionette_sinks_core PUBLIC
  marionette::sinks_formats marionette::sensor_core marionette::synthesizer_core Boost::headers PkgConfig::MOSQUITTO Threads::Threads)

marionette_add_plugin(marionette_sinks SOURCES module.cpp LIBS marionette::sinks_core)
# The module exports only its entry symbol; keep the static code it links hidden too.
set_target_properties(marionette_sinks_formats marionette_sinks_core PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
