marionette_add_test(marionette_synthesizer_tests
  SOURCES
    bvh_test.cpp
    fastica_test.cpp
    retarget_test.cpp
    stage_test.cpp
    puppet_reference_test.cpp
    style_synthesis_test.cpp
    synth_eval_test.cpp
  LIBS marionette::synthesizer_core)
