# recognizer.dtw: segmentation, multidimensional DTW with templates and a null class, early
# recognition, variation features, template store and its REST resources (paper section 4).
add_library(marionette_recognizer_core STATIC
  dtw.cpp
  features.cpp
  relative_rotation.cpp
  segmenter.cpp
  training.cpp
  classifier.cpp
  settings.cpp
  variation.cpp
  live_recognizer.cpp
  gesture_csv.cpp
  recording_fusion.cpp
  recording_preparation.cpp
  gesture_eval.cpp
  template_store.cpp
  recognizer_stage.cpp)
add_library(marionette::recognizer_core ALIAS marionette_recognizer_core)
target_include_directories(marionette_recognizer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_recognizer_core PUBLIC marionette::api marionette::fusion_core nlohmann_json::nlohmann_json
                                                       fmt::fmt)

marionette_add_plugin(marionette_recognizer SOURCES module.cpp LIBS marionette::recognizer_core)
