# Google Benchmark kernels, one folder per part, and the end-to-end tools.
foreach(part server sensor fusion recognizer synthesizer sinks e2e)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
