# Test-only stage plugins (never shipped in plugins/): a working module with known behaviour and
# deliberately broken ones for the registry's statuses.
add_library(marionette_test_stages_core STATIC test_stages.cpp)
add_library(marionette::test_stages_core ALIAS marionette_test_stages_core)
target_include_directories(marionette_test_stages_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_test_stages_core PUBLIC marionette::api Threads::Threads)

add_library(marionette_test_stages MODULE test_stages_module.cpp)
target_link_libraries(marionette_test_stages PRIVATE marionette_test_stages_core)
set_target_properties(marionette_test_stages PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/plugins)

# A module whose stage takes a shipped stage's id (the registry's override rule).
add_library(shadow_fusion MODULE shadow_fusion.cpp)
target_link_libraries(shadow_fusion PRIVATE marionette::api)
set_target_properties(shadow_fusion PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/shadow-plugins)

set(broken_kinds no_entry newer_minor other_major init_fails no_factory bad_schema)
set(kind 0)
foreach(name ${broken_kinds})
  add_library(broken_${name} MODULE broken_modules.cpp)
  target_link_libraries(broken_${name} PRIVATE marionette::api)
  target_compile_definitions(broken_${name} PRIVATE BROKEN_KIND=${kind})
  set_target_properties(broken_${name} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests/broken-plugins)
  list(APPEND broken_targets broken_${name})
  math(EXPR kind "${kind} + 1")
endforeach()
add_custom_target(marionette_test_plugins DEPENDS marionette_test_stages shadow_fusion ${broken_targets})

# plugin.h is a C ABI: it must compile as C11 with every warning an error.
add_library(marionette_plugin_h_c11 OBJECT plugin_h_c11.c)
target_link_libraries(marionette_plugin_h_c11 PRIVATE marionette::api)
set_target_properties(marionette_plugin_h_c11 PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(marionette_plugin_h_c11 PRIVATE -Wall -Wextra -Wpedantic -Werror)
add_dependencies(marionette_test_plugins marionette_plugin_h_c11)

# Each shipped module exports its entry symbol and nothing else (cmake/plugin_exports.map).
get_property(shipped_modules GLOBAL PROPERTY MARIONETTE_PLUGINS)
set(shipped_module_files)
foreach(module ${shipped_modules})
  list(APPEND shipped_module_files $<TARGET_FILE:${module}>)
endforeach()
add_test(NAME Plugins.ShippedModulesExportOnlyTheirEntrySymbol
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/only_the_entry_is_exported ${shipped_module_files})
set_tests_properties(Plugins.ShippedModulesExportOnlyTheirEntrySymbol PROPERTIES LABELS unit)
