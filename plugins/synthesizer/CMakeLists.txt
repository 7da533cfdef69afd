# Synthesizer: motion database, retargeting, FastICA style synthesis, the synthesizer.ica stage.
add_library(marionette_synthesizer_core STATIC
  avatar_clip.cpp
  avatar_skeleton.cpp
  bvh.cpp
  fastica.cpp
  ica_stage.cpp
  joint_limits.cpp
  mappings.cpp
  motion_database.cpp
  motion_metrics.cpp
  plugin_entry.cpp
  pose_player.cpp
  puppet_reference.cpp
  retarget.cpp
  style_synthesis.cpp
  synth_eval.cpp
)
add_library(marionette::synthesizer_core ALIAS marionette_synthesizer_core)
target_include_directories(marionette_synthesizer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_synthesizer_core PUBLIC marionette::api Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json)
set_target_properties(marionette_synthesizer_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

marionette_add_plugin(marionette_synthesizer SOURCES module.cpp LIBS marionette::synthesizer_core)
