# tests for hal/
cncfnn_add_test(test_hal_emulated SOURCES emulated_test.cpp LIBS cncfnn_hal)
cncfnn_add_test(test_hal_sim_fanuc SOURCES sim_fanuc_test.cpp LIBS cncfnn_hal)
cncfnn_add_test(test_hal_backend_factory SOURCES backend_factory_test.cpp LIBS cncfnn_hal)
