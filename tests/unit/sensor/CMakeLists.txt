marionette_add_test(marionette_sensor_tests
  SOURCES
    csv_parser_test.cpp
    json_parser_test.cpp
    binary_codec_test.cpp
    network_sources_test.cpp
    sample_checker_test.cpp
    serial_source_test.cpp
    replay_source_test.cpp
    simulate_test.cpp
    plugin_entry_test.cpp
  LIBS marionette::sensor_core util)
