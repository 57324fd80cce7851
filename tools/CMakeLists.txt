find_package(CLI11 CONFIG QUIET)

add_executable(fnnctl fnnctl.cpp)
target_link_libraries(fnnctl PRIVATE cncfnn_core cncfnn_model_store)
cncfnn_set_warnings(fnnctl)
