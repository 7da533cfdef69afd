# One folder per plugin: a static core library (all the logic) and a thin loadable module.
foreach(plugin sensor fusion recognizer synthesizer sinks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${plugin}/CMakeLists.txt)
    add_subdirectory(${plugin})
  endif()
endforeach()
