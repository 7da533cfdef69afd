marionette_add_test(marionette_fusion_tests
  SOURCES
    lowpass_test.cpp
    paper_filter_test.cpp
    robust_filter_test.cpp
    fusion_params_test.cpp
    complementary_stage_test.cpp
    fusion_eval_test.cpp
  LIBS marionette::fusion_core)
# The calibration procedures, tested on the distorted synthetic sensor of the sensor plugin.
marionette_add_test(marionette_fusion_calibration_tests
  SOURCES
    ellipsoid_fit_test.cpp
    gyro_bias_calibration_test.cpp
    accel_calibration_test.cpp
    calibrated_heading_test.cpp
  LIBS marionette::fusion_core marionette::sensor_core)
