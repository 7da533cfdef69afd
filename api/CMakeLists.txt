# The plugin SDK: the C ABI header and the header-only C++ helper.
add_library(marionette_api INTERFACE)
add_library(marionette::api ALIAS marionette_api)
target_include_directories(marionette_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(marionette_api INTERFACE nlohmann_json::nlohmann_json)
