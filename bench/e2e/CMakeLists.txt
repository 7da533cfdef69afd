# End-to-end tools against a running daemon (see docs/benchmarks.md).
add_executable(ws_fanout ws_fanout.cpp)
target_link_libraries(ws_fanout PRIVATE Boost::headers CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(ws_fanout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# Sample sent over TCP to pose received over /ws, through the real stages; also the soak.
add_executable(marionette_e2e_latency e2e_latency.cpp daemon_under_test.cpp pose_clients.cpp sensor_feed.cpp)
target_link_libraries(marionette_e2e_latency PRIVATE Boost::headers CLI11::CLI11 fmt::fmt
                      nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(marionette_e2e_latency PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
