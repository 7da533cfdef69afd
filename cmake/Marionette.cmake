# Helpers shared by every part of the build.

# marionette_add_plugin(), shared with the installed SDK.
include(${CMAKE_CURRENT_LIST_DIR}/MarionettePlugin.cmake)

# marionette_add_test(<target> SOURCES <files>... [LIBS <targets>...] [LABELS <labels>...])
# A GoogleTest executable whose tests are registered with CTest one by one.
function(marionette_add_test target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${target} ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE GTest::gtest GTest::gtest_main ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_compile_definitions(${target} PRIVATE
    MARIONETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MARIONETTE_BINARY_DIR="${CMAKE_BINARY_DIR}"
    MARIONETTE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  if(NOT ARG_LABELS)
    set(ARG_LABELS unit)
  endif()
  # Integration tests start real daemons and measure delivery: run them one at a time.
  set(serial FALSE)
  if("integration" IN_LIST ARG_LABELS)
    set(serial TRUE)
  endif()
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${ARG_LABELS}" RUN_SERIAL ${serial}
    DISCOVERY_TIMEOUT 60)
endfunction()
