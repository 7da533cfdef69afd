marionette_add_test(marionette_server_tests
  SOURCES json_schema_test.cpp config_test.cpp registry_test.cpp pipeline_test.cpp router_test.cpp
          encode_test.cpp static_files_test.cpp atomic_file_test.cpp
          control_message_test.cpp fault_log_test.cpp access_policy_test.cpp json_limits_test.cpp
          path_params_test.cpp own_files_test.cpp
  LIBS marionette::server marionette::test_stages_core)
add_dependencies(marionette_server_tests marionette_test_plugins)
