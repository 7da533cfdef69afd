# Integration tests: the real daemon binary, started per test on a free port, over real sockets.
marionette_add_test(marionette_daemon_tests
  SOURCES daemon_test.cpp sensor_chain_test.cpp
    fault_test.cpp recognizer_chain_test.cpp synthesizer_chain_test.cpp security_test.cpp plugin_sdk_test.cpp
    pipeline_edit_test.cpp sensor_view_test.cpp calibration_test.cpp pose_reset_test.cpp durable_edit_test.cpp
    demo_story_test.cpp
    support/daemon_process.cpp support/chain_support.cpp
  LIBS Boost::headers nlohmann_json::nlohmann_json Threads::Threads marionette_test_support
  LABELS integration)
target_include_directories(marionette_daemon_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(MARIONETTE_SANITIZE)
  # The out-of-descriptors test runs a daemon built without sanitizers (security_test.cpp).
  target_compile_definitions(marionette_daemon_tests PRIVATE MARIONETTE_SANITIZED)
endif()
# Beast's HTTP and WebSocket headers are most of the compile time: parse them once.
target_precompile_headers(marionette_daemon_tests PRIVATE
  <boost/asio.hpp> <boost/beast/core.hpp> <boost/beast/http.hpp> <boost/beast/websocket.hpp>
  <nlohmann/json.hpp> <gtest/gtest.h>)
add_dependencies(marionette_daemon_tests marionette marionette_test_plugins)
# The stage-chain tests load the real stage modules from build/plugins.
get_property(marionette_plugin_modules GLOBAL PROPERTY MARIONETTE_PLUGINS)
add_dependencies(marionette_daemon_tests ${marionette_plugin_modules})
# Outputs: binary poses on /ws, recordings, their replay and BVH export, the OpenAPI document
# against the routes the daemon registers and its examples against their schemas (with the
# daemon's own validator); they load the real stage modules, sink.recorder among them.
target_sources(marionette_daemon_tests PRIVATE outputs_test.cpp recording_test.cpp)
target_link_libraries(marionette_daemon_tests PRIVATE marionette::server)
add_dependencies(marionette_daemon_tests marionette_sensor marionette_fusion marionette_recognizer
  marionette_synthesizer marionette_sinks)
