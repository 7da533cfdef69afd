add_executable(marionette_synthesizer_bench synthesizer_bench.cpp)
target_link_libraries(marionette_synthesizer_bench PRIVATE marionette::synthesizer_core benchmark::benchmark)
target_compile_definitions(marionette_synthesizer_bench PRIVATE MARIONETTE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
