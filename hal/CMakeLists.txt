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
target_link_libraries(cncfnn_hal PUBLIC cncfnn_core cncfnn_sim cncfnn_hal_socketcan)
cncfnn_set_warnings(cncfnn_hal)
# hal targets

# cncfnn_can_protocol: frame encoding/decoding and E2E checks, pure functions
# without Linux headers, shared by the SocketCAN backends and the bus peer.
add_library(cncfnn_can_protocol STATIC
  can_protocol.cpp
)
target_include_directories(cncfnn_can_protocol PUBLIC ${PROJECT_SOURCE_DIR})
cncfnn_set_warnings(cncfnn_can_protocol)

# cncfnn_hal_socketcan: the SocketCAN force and CNC backends (Linux raw CAN
# sockets). Builds on any Linux; needs a CAN kernel (or the HIL VM) to run.
add_library(cncfnn_hal_socketcan STATIC
  can_bus_state.cpp
  can_heartbeat.cpp
  socketcan_cnc_interface.cpp
  socketcan_config.cpp
  socketcan_force_source.cpp
  socketcan_socket.cpp
  socketcan_stats.cpp
)
target_include_directories(cncfnn_hal_socketcan PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cncfnn_hal_socketcan PUBLIC cncfnn_can_protocol)
cncfnn_set_warnings(cncfnn_hal_socketcan)
