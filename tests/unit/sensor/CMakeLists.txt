marionette_add_test(marionette_sensor_tests
  SOURCES
    csv_parser_test.cpp
    json_parser_test.cpp
    binary_codec_test.cpp
  LIBS marionette::sensor_core)
