marionette_add_test(marionette_server_tests
  SOURCES json_schema_test.cpp config_test.cpp registry_test.cpp pipeline_test.cpp router_test.cpp
          encode_test.cpp static_files_test.cpp atomic_file_test.cpp write_behind_test.cpp
          control_message_test.cpp fault_log_test.cpp access_policy_test.cpp json_limits_test.cpp
          path_params_test.cpp own_files_test.cpp serial_ports_test.cpp fanout_test.cpp
  LIBS marionette::server marionette::test_stages_core)
add_dependencies(marionette_server_tests marionette_test_plugins)

# The sensor set-up checks, fed by the synthetic sensor. A program of its own: it counts the heap
# allocations of the whole process.
if(TARGET marionette::sensor_check AND TARGET marionette::sensor_core)
  marionette_add_test(marionette_sensor_monitor_tests
    SOURCES sensor_monitor_test.cpp
    LIBS marionette::sensor_check marionette::sensor_core)
endif()
