# tests for sim/
cncfnn_add_test(test_sim_milling_force SOURCES milling_force_model_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_instruments SOURCES instruments_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_fanuc_cnc SOURCES fanuc_cnc_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_machine_model SOURCES machine_model_test.cpp LIBS cncfnn_sim)
