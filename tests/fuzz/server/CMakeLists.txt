# libFuzzer targets of the daemon: the config loader, request bodies at depth, the /ws topic lists
# and control messages.
marionette_add_fuzzer(marionette_server_config_fuzzer SOURCES config_fuzzer.cpp LIBS marionette::server)
marionette_add_fuzzer(marionette_server_ws_topics_fuzzer SOURCES ws_topics_fuzzer.cpp LIBS marionette::server)
marionette_add_fuzzer(marionette_server_ws_control_fuzzer SOURCES control_message_fuzzer.cpp LIBS marionette::server)
marionette_add_fuzzer(marionette_server_request_body_fuzzer SOURCES request_body_fuzzer.cpp LIBS marionette::server)
