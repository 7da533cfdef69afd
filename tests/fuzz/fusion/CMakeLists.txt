# libFuzzer targets of the fusion plugin: the filters on arbitrary samples, the BROAD CSV reader.
marionette_add_fuzzer(marionette_fusion_engine_fuzzer SOURCES engine_fuzzer.cpp LIBS marionette::fusion_core)
marionette_add_fuzzer(marionette_fusion_csv_fuzzer SOURCES csv_fuzzer.cpp LIBS marionette::fusion_core)
