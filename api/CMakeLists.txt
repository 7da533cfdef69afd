# The plugin SDK: the C ABI header and the header-only C++ helper. Installed as marionette::sdk
# (cmake/MarionetteInstall.cmake); marionette::sdk is also its name in this build, so that
# marionette_add_plugin() links the same target in both.
add_library(marionette_api INTERFACE)
add_library(marionette::api ALIAS marionette_api)
add_library(marionette::sdk ALIAS marionette_api)
set_target_properties(marionette_api PROPERTIES EXPORT_NAME sdk)
target_include_directories(marionette_api INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(marionette_api INTERFACE nlohmann_json::nlohmann_json)
# pose_codec.hpp uses std::bit_cast.
target_compile_features(marionette_api INTERFACE cxx_std_20)
