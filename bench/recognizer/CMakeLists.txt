# Recognizer benchmarks (DTW kernels, live recognition cost, the cost of a template edit). The
# accuracy figures come from `marionette gesture-eval`.
add_executable(marionette_recognizer_bench dtw_bench.cpp template_store_bench.cpp)
target_link_libraries(marionette_recognizer_bench PRIVATE marionette::recognizer_core benchmark::benchmark)
target_compile_definitions(marionette_recognizer_bench PRIVATE MARIONETTE_DEMO_DIR="${PROJECT_SOURCE_DIR}/data/demo")
