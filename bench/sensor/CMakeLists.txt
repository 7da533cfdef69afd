add_executable(marionette_sensor_bench parse_bench.cpp)
target_link_libraries(marionette_sensor_bench PRIVATE marionette::sensor_core benchmark::benchmark)
target_compile_definitions(marionette_sensor_bench PRIVATE MARIONETTE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
