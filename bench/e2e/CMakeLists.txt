# End-to-end tools against a running daemon (see docs/benchmarks.md).
add_executable(ws_fanout ws_fanout.cpp)
target_link_libraries(ws_fanout PRIVATE Boost::headers CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json Threads::Threads)
set_target_properties(ws_fanout PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
