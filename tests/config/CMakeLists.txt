# tests for config/
cncfnn_add_test(test_yaml_reader SOURCES yaml_reader_test.cpp LIBS cncfnn_config)
