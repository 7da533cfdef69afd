# marionette_add_plugin(<target> SOURCES <files>... [LIBS <targets>...])
# A loadable stage module, exporting only the entry symbol. The daemon's own build puts it in
# build/plugins (MARIONETTE_PLUGIN_OUTPUT_DIR); a plugin's own project, in its
# CMAKE_LIBRARY_OUTPUT_DIRECTORY or the current binary dir.
# One definition for both: the daemon's build includes this file from cmake/Marionette.cmake, an
# installed SDK from MarionetteConfig.cmake; plugin_exports.map is beside it in both places.
include_guard(GLOBAL)

function(marionette_add_plugin target)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(exports ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/plugin_exports.map)
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE marionette::sdk ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LINK_DEPENDS ${exports})
  if(DEFINED MARIONETTE_PLUGIN_OUTPUT_DIR)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${MARIONETTE_PLUGIN_OUTPUT_DIR})
  endif()
  # Hidden visibility covers the module's own code, not the static libraries it links nor Boost's
  # unique symbols, which bind process-wide despite RTLD_LOCAL: the version script keeps only the
  # entry symbol.
  target_link_options(${target} PRIVATE "LINKER:--version-script=${exports}")
  set_property(GLOBAL APPEND PROPERTY MARIONETTE_PLUGINS ${target})
endfunction()
