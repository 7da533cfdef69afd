# One libFuzzer target per sensor wire format.
foreach(format csv json binary)
  marionette_add_fuzzer(marionette_sensor_${format}_fuzzer SOURCES ${format}_fuzzer.cpp LIBS marionette::sensor_formats)
  target_include_directories(marionette_sensor_${format}_fuzzer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endforeach()
