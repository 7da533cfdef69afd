# Unit tests: one folder per part, each linking that part's core library directly.
foreach(part server sensor fusion recognizer synthesizer sinks)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
