# Recognizer benchmarks (DTW kernels, live recognition cost) and the stand-alone eval front end.
add_executable(marionette_recognizer_eval gesture_eval_main.cpp)
target_link_libraries(marionette_recognizer_eval PRIVATE marionette::recognizer_core CLI11::CLI11)
add_executable(marionette_recognizer_bench dtw_bench.cpp)
target_link_libraries(marionette_recognizer_bench PRIVATE marionette::recognizer_core benchmark::benchmark)
