# sim targets

# cncfnn_can_peer: the CAN bus peer (dynamometer node + FANUC gateway) for the
# HIL tests and tools/cncfnn-canpeer. Speaks the protocol of hal/can_protocol.
add_library(cncfnn_can_peer STATIC
  can_bus_peer.cpp
)
target_include_directories(cncfnn_can_peer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cncfnn_can_peer PUBLIC cncfnn_hal_socketcan)
cncfnn_set_warnings(cncfnn_can_peer)
