# tools targets
# cncfnn-sim: the closed-loop simulator on the command line.
add_executable(cncfnn-sim cncfnn_sim.cpp)
target_link_libraries(cncfnn-sim PRIVATE cncfnn_sim cncfnn_model_store)
cncfnn_set_warnings(cncfnn-sim)
