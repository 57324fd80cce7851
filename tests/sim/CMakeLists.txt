# tests for sim/
cncfnn_add_test(test_sim_milling_force SOURCES milling_force_model_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_instruments SOURCES instruments_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_fanuc_cnc SOURCES fanuc_cnc_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_machine_model SOURCES machine_model_test.cpp LIBS cncfnn_sim)
cncfnn_add_test(test_sim_scenario SOURCES scenario_test.cpp LIBS cncfnn_sim)
target_compile_definitions(test_sim_scenario PRIVATE CNCFNN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
cncfnn_add_test(test_sim_closed_loop SOURCES closed_loop_runner_test.cpp LIBS cncfnn_sim)
target_compile_definitions(test_sim_closed_loop PRIVATE CNCFNN_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/scenarios")
