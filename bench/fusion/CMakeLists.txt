add_executable(marionette_fusion_bench fusion_bench.cpp)
target_link_libraries(marionette_fusion_bench PRIVATE marionette::fusion_core benchmark::benchmark)
target_compile_definitions(marionette_fusion_bench PRIVATE MARIONETTE_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
