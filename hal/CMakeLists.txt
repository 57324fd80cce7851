# hal targets

# cncfnn_can_protocol: frame encoding/decoding and E2E checks, pure functions
# without Linux headers, shared by the SocketCAN backends and the bus peer.
add_library(cncfnn_can_protocol STATIC
  can_protocol.cpp
)
target_include_directories(cncfnn_can_protocol PUBLIC ${PROJECT_SOURCE_DIR})
cncfnn_set_warnings(cncfnn_can_protocol)
