# Embeds api/openapi.yaml into the daemon (daemon/openapi_document.hpp): the file is read at build
# time into a generated source, rebuilt whenever the document changes. Included from
# server/CMakeLists.txt after marionette_server is defined.
set(marionette_openapi_yaml ${PROJECT_SOURCE_DIR}/api/openapi.yaml)
set(marionette_openapi_cpp ${CMAKE_CURRENT_BINARY_DIR}/openapi_document.cpp)
add_custom_command(
  OUTPUT ${marionette_openapi_cpp}
  COMMAND ${CMAKE_COMMAND} -DIN=${marionette_openapi_yaml} -DOUT=${marionette_openapi_cpp}
    -P ${CMAKE_CURRENT_LIST_DIR}/embed_openapi.cmake
  DEPENDS ${marionette_openapi_yaml} ${CMAKE_CURRENT_LIST_DIR}/embed_openapi.cmake
  COMMENT "Embedding api/openapi.yaml"
  VERBATIM)
target_sources(marionette_server PRIVATE ${marionette_openapi_cpp})
# Its own object: an edit of the document recompiles only it, not a unity batch of the daemon.
set_source_files_properties(${marionette_openapi_cpp} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
  SKIP_PRECOMPILE_HEADERS ON)
