# hal/: hardware backends behind the narrow interfaces (force_source.hpp,
# cnc_interface.hpp). `emulated` and `sim_fanuc` run on the embedded machine
# of sim/; the SocketCAN backends add their files here.
add_library(cncfnn_hal STATIC
  embedded_machine.cpp
  emulated_force_source.cpp
  sim_fanuc_cnc.cpp
  backend_factory.cpp
)
target_include_directories(cncfnn_hal PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cncfnn_hal PUBLIC cncfnn_core cncfnn_sim)
cncfnn_set_warnings(cncfnn_hal)
