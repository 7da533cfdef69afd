# install() rules, in two components:
#   runtime  the daemon, every shipped module and the viewer;
#   sdk      the plugin headers, the CMake package (find_package(Marionette): marionette::sdk and
#            marionette_add_plugin()) and marionette.pc.
include(CMakePackageConfigHelpers)
set(MARIONETTE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Marionette)

install(TARGETS marionette RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
get_property(shipped_modules GLOBAL PROPERTY MARIONETTE_PLUGINS)
if(shipped_modules)
  install(TARGETS ${shipped_modules}
    LIBRARY DESTINATION ${MARIONETTE_INSTALL_PLUGINDIR} COMPONENT runtime)
endif()
install(FILES web/index.html web/style.css DESTINATION ${MARIONETTE_INSTALL_WEBDIR} COMPONENT runtime)
install(DIRECTORY web/js DESTINATION ${MARIONETTE_INSTALL_WEBDIR} COMPONENT runtime)
# web/vendor/ (three.js) is copied from node_modules by scripts/bootstrap: installed when present.
install(DIRECTORY web/vendor DESTINATION ${MARIONETTE_INSTALL_WEBDIR} COMPONENT runtime OPTIONAL
  PATTERN .gitignore EXCLUDE)

install(DIRECTORY api/marionette/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/marionette COMPONENT sdk
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
install(TARGETS marionette_api EXPORT MarionetteTargets COMPONENT sdk
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT MarionetteTargets NAMESPACE marionette:: DESTINATION ${MARIONETTE_INSTALL_CMAKEDIR}
  COMPONENT sdk)
configure_package_config_file(cmake/MarionetteConfig.cmake.in ${PROJECT_BINARY_DIR}/MarionetteConfig.cmake
  INSTALL_DESTINATION ${MARIONETTE_INSTALL_CMAKEDIR}
  PATH_VARS MARIONETTE_INSTALL_PLUGINDIR NO_SET_AND_CHECK_MACRO)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/MarionetteConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES
    ${PROJECT_BINARY_DIR}/MarionetteConfig.cmake
    ${PROJECT_BINARY_DIR}/MarionetteConfigVersion.cmake
    cmake/MarionettePlugin.cmake
    cmake/plugin_exports.map
  DESTINATION ${MARIONETTE_INSTALL_CMAKEDIR} COMPONENT sdk)

# marionette.pc finds its prefix from its own folder (${pcfiledir}), so that an installed tree
# also works when moved, or installed with --prefix elsewhere than configured.
file(RELATIVE_PATH pc_prefix ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" pc_prefix "${pc_prefix}")
set(pc_includedir ${CMAKE_INSTALL_INCLUDEDIR})
set(pc_plugindir ${MARIONETTE_INSTALL_PLUGINDIR})
foreach(var pc_includedir pc_plugindir)
  if(NOT IS_ABSOLUTE ${${var}})
    set(${var} "\${prefix}/${${var}}")
  endif()
endforeach()
configure_file(cmake/marionette.pc.in ${PROJECT_BINARY_DIR}/marionette.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/marionette.pc
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT sdk)
