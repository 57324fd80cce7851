# tools targets
add_executable(cncfnn-robot cncfnn-robot.cpp)
target_link_libraries(cncfnn-robot PRIVATE cncfnn_sim_robot_experiment)
cncfnn_set_warnings(cncfnn-robot)
