# The fusion plugin: calibration, low-pass, the complementary filter (paper and robust modes),
# gravity removal, the BROAD eval the CLI runs, and the calibration procedures (gyro offset at
# rest, magnetometer ellipsoid fit, six-pose accelerometer).
add_library(marionette_fusion_core STATIC
  lowpass.cpp
  preprocessing.cpp
  paper_filter.cpp
  rest_detector.cpp
  gyro_bias_estimator.cpp
  mag_disturbance.cpp
  robust_filter.cpp
  fusion_params.cpp
  fusion_params_schema.cpp
  fusion_engine.cpp
  complementary_stage.cpp
  broad_csv.cpp
  broad_metric.cpp
  fusion_eval.cpp
  raw_rest_tracker.cpp
  gyro_bias_calibration.cpp
  sphere_coverage.cpp
  ellipsoid_fit.cpp
  mag_calibration.cpp
  accel_calibration.cpp
  calibration_session.cpp)
add_library(marionette::fusion_core ALIAS marionette_fusion_core)
target_include_directories(marionette_fusion_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_fusion_core PUBLIC marionette::api nlohmann_json::nlohmann_json fmt::fmt
  Eigen3::Eigen)
# The module exports only its entry symbol, not the core's functions.
set_target_properties(marionette_fusion_core PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

marionette_add_plugin(marionette_fusion SOURCES module.cpp LIBS marionette::fusion_core)

# The per-sample filter code is a chain of small scalar steps; -O3's inlining and vectorisation
# of the filter banks makes it about 40 % faster than -O2 (bench/fusion).
set_source_files_properties(lowpass.cpp rest_detector.cpp gyro_bias_estimator.cpp mag_disturbance.cpp
  robust_filter.cpp paper_filter.cpp preprocessing.cpp fusion_engine.cpp
  PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O3>")
