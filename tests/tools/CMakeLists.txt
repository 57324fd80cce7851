cncfnn_add_test(test_fnnctl SOURCES fnnctl_test.cpp LIBS cncfnn_model_store)
target_compile_definitions(test_fnnctl PRIVATE FNNCTL_PATH="$<TARGET_FILE:fnnctl>")
add_dependencies(test_fnnctl fnnctl)
