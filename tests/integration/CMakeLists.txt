# Integration tests: the real daemon binary, started per test on a free port, over real sockets.
add_library(marionette_it_support STATIC support/daemon_process.cpp)
target_include_directories(marionette_it_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(marionette_it_support PUBLIC
  MARIONETTE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MARIONETTE_BINARY_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(marionette_it_support PUBLIC Boost::headers nlohmann_json::nlohmann_json Threads::Threads)

marionette_add_test(marionette_daemon_tests SOURCES daemon_test.cpp LIBS marionette_it_support LABELS integration)
add_dependencies(marionette_daemon_tests marionette marionette_test_plugins)
