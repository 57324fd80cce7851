# hal/: the narrow interfaces (force_source.hpp, cnc_interface.hpp,
# hal_status.hpp, monotonic_clock.hpp) and the SocketCAN backends. Depends on
# core types only: the simulated backends live in sim/, above it.
add_library(cncfnn_hal INTERFACE)
cncfnn_layer(cncfnn_hal hal)
target_link_libraries(cncfnn_hal INTERFACE cncfnn_core)

# cncfnn_can_protocol: frame encoding/decoding and E2E checks, pure functions
# without Linux headers, shared by the SocketCAN backends and the bus peer.
add_library(cncfnn_can_protocol STATIC
  can_protocol.cpp
)
cncfnn_layer(cncfnn_can_protocol hal)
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
cncfnn_layer(cncfnn_hal_socketcan hal)
target_link_libraries(cncfnn_hal_socketcan PUBLIC cncfnn_hal cncfnn_can_protocol)
cncfnn_set_warnings(cncfnn_hal_socketcan)

# cncfnn_hal_linuxcnc_logic: the `linuxcnc` CNC backend and force source without LinuxCNC's
# headers (pin mapping, the interface over pin slots): always built, so its
# unit and allocation tests run anywhere.
add_library(cncfnn_hal_linuxcnc_logic STATIC
  linuxcnc_cnc_interface.cpp
  linuxcnc_config.cpp
  linuxcnc_force_source.cpp
  linuxcnc_pin_mapping.cpp
)
cncfnn_layer(cncfnn_hal_linuxcnc_logic hal)
target_link_libraries(cncfnn_hal_linuxcnc_logic PUBLIC cncfnn_hal)
cncfnn_set_warnings(cncfnn_hal_linuxcnc_logic)

# cncfnn_hal_linuxcnc: the userspace HAL component (LinuxCNC's hal.h, ULAPI),
# only where linuxcnc-uspace-dev is installed (docs/linuxcnc.md).
set(CNCFNN_WITH_LINUXCNC AUTO CACHE STRING "Build the LinuxCNC backend: AUTO (if linuxcnc-uspace-dev is found), ON, OFF")
set_property(CACHE CNCFNN_WITH_LINUXCNC PROPERTY STRINGS AUTO ON OFF)
set(CNCFNN_HAVE_LINUXCNC OFF)
if(NOT CNCFNN_WITH_LINUXCNC STREQUAL "OFF")
  # Only the header: liblinuxcnchal is opened at run time (dlopen), so
  # cncfnnd runs without LinuxCNC installed.
  find_path(LINUXCNC_INCLUDE_DIR hal.h PATHS /usr/include/linuxcnc NO_DEFAULT_PATH)
  if(LINUXCNC_INCLUDE_DIR)
    set(CNCFNN_HAVE_LINUXCNC ON)
  elseif(CNCFNN_WITH_LINUXCNC STREQUAL "ON")
    message(FATAL_ERROR "CNCFNN_WITH_LINUXCNC=ON but LinuxCNC's hal.h was not found: apt-get install linuxcnc-uspace-dev")
  endif()
endif()
set(CNCFNN_HAVE_LINUXCNC ${CNCFNN_HAVE_LINUXCNC} PARENT_SCOPE)
if(CNCFNN_HAVE_LINUXCNC)
  message(STATUS "cncfnn: LinuxCNC backend built (${LINUXCNC_INCLUDE_DIR}/hal.h; liblinuxcnchal.so.0 is opened at run time)")
  add_library(cncfnn_hal_linuxcnc STATIC linuxcnc_hal_component.cpp)
  cncfnn_layer(cncfnn_hal_linuxcnc hal)
  # SYSTEM: hal.h is LinuxCNC's C header, not held to our warnings.
  target_include_directories(cncfnn_hal_linuxcnc SYSTEM PRIVATE ${LINUXCNC_INCLUDE_DIR})
  target_compile_definitions(cncfnn_hal_linuxcnc PRIVATE ULAPI)
  target_link_libraries(cncfnn_hal_linuxcnc PUBLIC cncfnn_hal_linuxcnc_logic ${CMAKE_DL_LIBS})
  cncfnn_set_warnings(cncfnn_hal_linuxcnc)
else()
  message(STATUS "cncfnn: no linuxcnc-uspace-dev (hal.h): the LinuxCNC backend is not built")
endif()

# cncfnn_hal_comedi_logic: the `comedi` force source without comedilib
# (config checks, raw -> N, fault mapping): always built, so its unit and
# allocation tests run anywhere.
add_library(cncfnn_hal_comedi_logic STATIC
  comedi_config.cpp
  comedi_scan_decoder.cpp
)
cncfnn_layer(cncfnn_hal_comedi_logic hal)
target_link_libraries(cncfnn_hal_comedi_logic PUBLIC cncfnn_hal)
cncfnn_set_warnings(cncfnn_hal_comedi_logic)

# cncfnn_hal_comedi: the device side through comedilib (libcomedi-dev,
# pkg-config comedilib), only where it is installed (docs/hardware.md).
set(CNCFNN_WITH_COMEDI AUTO CACHE STRING "Build the comedi force source: AUTO (if libcomedi-dev is found), ON, OFF")
set_property(CACHE CNCFNN_WITH_COMEDI PROPERTY STRINGS AUTO ON OFF)
set(CNCFNN_HAVE_COMEDI OFF)
if(NOT CNCFNN_WITH_COMEDI STREQUAL "OFF")
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(COMEDILIB IMPORTED_TARGET GLOBAL comedilib)
  if(COMEDILIB_FOUND)
    set(CNCFNN_HAVE_COMEDI ON)
  elseif(CNCFNN_WITH_COMEDI STREQUAL "ON")
    message(FATAL_ERROR "CNCFNN_WITH_COMEDI=ON but pkg-config finds no comedilib: apt-get install libcomedi-dev")
  endif()
endif()
set(CNCFNN_HAVE_COMEDI ${CNCFNN_HAVE_COMEDI} PARENT_SCOPE)
if(CNCFNN_HAVE_COMEDI)
  message(STATUS "cncfnn: comedi force source built (comedilib ${COMEDILIB_VERSION})")
  add_library(cncfnn_hal_comedi STATIC comedi_device.cpp comedi_force_source.cpp)
  cncfnn_layer(cncfnn_hal_comedi hal)
  target_link_libraries(cncfnn_hal_comedi PUBLIC cncfnn_hal_comedi_logic PRIVATE PkgConfig::COMEDILIB)
  cncfnn_set_warnings(cncfnn_hal_comedi)
else()
  message(STATUS "cncfnn: no libcomedi-dev (pkg-config comedilib): the comedi force source is not built")
endif()
