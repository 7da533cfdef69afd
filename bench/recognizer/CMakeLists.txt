# Recognizer benchmarks (DTW kernels, live recognition cost). The eval is `marionette gesture-eval`.
add_executable(marionette_recognizer_bench dtw_bench.cpp)
target_link_libraries(marionette_recognizer_bench PRIVATE marionette::recognizer_core benchmark::benchmark)
