marionette_add_test(marionette_recognizer_tests
  SOURCES dtw_test.cpp segmenter_test.cpp training_test.cpp live_recognizer_test.cpp stage_test.cpp
          template_store_test.cpp gesture_csv_test.cpp
          accuracy_test.cpp features_test.cpp
  LIBS marionette::recognizer_core)
