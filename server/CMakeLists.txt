add_subdirectory(sensor_check)
# The daemon: everything but main() is in a static library so tests can link it.
add_library(marionette_server STATIC
  config/json_schema.cpp
  config/config.cpp
  config/path_params.cpp
  config/overlay.cpp
  registry/registry.cpp
  pipeline/owned_message.cpp
  pipeline/pipeline.cpp
  http/percent_decode.cpp
  http/types.cpp
  stats/fault_log.cpp
  http/static_files.cpp
  http/access_policy.cpp
  http/server.cpp
  ws/encode.cpp
  ws/control_message.cpp
  ws/client_socket.cpp
  ws/frame.cpp
  ws/hub.cpp
  ws/session.cpp
  daemon/metrics.cpp
  daemon/rest_bridge.cpp
  daemon/pipeline_editor.cpp
  daemon/sensor_watch.cpp
  daemon/serial_ports.cpp
  daemon/own_files.cpp
  daemon/served_openapi.cpp
  daemon/daemon.cpp)
add_library(marionette::server ALIAS marionette_server)
# GET /api/openapi.yaml serves api/openapi.yaml, embedded at build time.
include(daemon/openapi_document.cmake)
target_include_directories(marionette_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# A daemon run from its build tree serves the viewer from the source tree it was configured from.
target_compile_definitions(marionette_server PRIVATE MARIONETTE_BUILD_TREE_WEB_DIR="${PROJECT_SOURCE_DIR}/web")
target_compile_definitions(marionette_server PUBLIC
  MARIONETTE_VERSION="${PROJECT_VERSION}"
  BOOST_ASIO_NO_DEPRECATED
  BOOST_BEAST_USE_STD_STRING_VIEW)
# The installed daemon finds its modules and its viewer relative to its own executable.
cmake_path(ABSOLUTE_PATH MARIONETTE_INSTALL_PLUGINDIR BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE plugin_dir)
cmake_path(ABSOLUTE_PATH MARIONETTE_INSTALL_WEBDIR BASE_DIRECTORY ${CMAKE_INSTALL_PREFIX}
  OUTPUT_VARIABLE web_dir)
file(RELATIVE_PATH plugin_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${plugin_dir})
file(RELATIVE_PATH web_dir_from_bin ${CMAKE_INSTALL_FULL_BINDIR} ${web_dir})
target_compile_definitions(marionette_server PUBLIC
  MARIONETTE_PLUGIN_DIR_FROM_BIN="${plugin_dir_from_bin}"
  MARIONETTE_WEB_DIR_FROM_BIN="${web_dir_from_bin}")
target_link_libraries(marionette_server PUBLIC
  marionette::api Boost::headers spdlog::spdlog fmt::fmt nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
target_link_libraries(marionette_server PRIVATE yaml-cpp)
target_link_libraries(marionette_server PUBLIC marionette::sensor_check)

add_executable(marionette cli/main.cpp cli/commands.cpp cli/inspect.cpp)
target_link_libraries(marionette PRIVATE marionette::server CLI11::CLI11)
# Stage modules resolve nothing from the host, but keep its symbols out of their way.
set_target_properties(marionette PROPERTIES ENABLE_EXPORTS OFF)

# The tools run the plugins' own cores (the same code as the stages), when they are built.
foreach(part fusion recognizer synthesizer sensor)
  if(TARGET marionette::${part}_core)
    string(TOUPPER ${part} upper)
    target_sources(marionette PRIVATE cli/${part}_tools.cpp)
    target_link_libraries(marionette PRIVATE marionette::${part}_core)
    target_compile_definitions(marionette PRIVATE MARIONETTE_HAVE_${upper})
  endif()
endforeach()

# Beast, Asio and JSON headers dominate compile time; precompile them once for the daemon.
target_precompile_headers(marionette_server PRIVATE
  <boost/asio.hpp> <boost/beast/core.hpp> <boost/beast/http.hpp> <boost/beast/websocket.hpp>
  <nlohmann/json.hpp> <spdlog/spdlog.h> <fmt/format.h>)
