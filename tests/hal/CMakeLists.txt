# tests for hal/
cncfnn_add_test(test_can_protocol SOURCES can_protocol_test.cpp LIBS cncfnn_can_protocol)
cncfnn_add_test(test_can_decoder_fuzz SOURCES can_decoder_fuzz_test.cpp LIBS cncfnn_can_protocol)
