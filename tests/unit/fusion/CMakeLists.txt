marionette_add_test(marionette_fusion_tests
  SOURCES
    lowpass_test.cpp
    paper_filter_test.cpp
    robust_filter_test.cpp
    fusion_params_test.cpp
    complementary_stage_test.cpp
    fusion_eval_test.cpp
  LIBS marionette::fusion_core)
