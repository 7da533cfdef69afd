marionette_add_test(marionette_recognizer_tests
  SOURCES dtw_test.cpp segmenter_test.cpp training_test.cpp live_recognizer_test.cpp stage_test.cpp
          template_store_test.cpp gesture_csv_test.cpp
          accuracy_test.cpp features_test.cpp
  LIBS marionette::recognizer_core)

# The development table's tool (bench/recognizer/generality.mjs) on its quickest set, so it keeps
# working: a row with the closed-set figure and the kept / rejected pair.
add_test(NAME RecognizerGenerality.TheToolPrintsTheFiguresOfEachCandidate
         COMMAND node ${PROJECT_SOURCE_DIR}/bench/recognizer/generality.mjs --bin $<TARGET_FILE:marionette>
                 --only racket defaults={} narrow={\"dtw\":{\"band\":0.1}})
set_tests_properties(RecognizerGenerality.TheToolPrintsTheFiguresOfEachCandidate PROPERTIES
  LABELS unit
  PASS_REGULAR_EXPRESSION "defaults  [|][|]  [0-9.]+ [|] [0-9.]+ / [0-9.]+\nnarrow  [|][|]  [0-9.]+ [|] [0-9.]+ / [0-9.]+")
