# libFuzzer target for the recognizer's template JSON (REST bodies and the import/export set).
marionette_add_fuzzer(marionette_recognizer_templates_fuzzer SOURCES templates_fuzzer.cpp
                      LIBS marionette::recognizer_core)
