# daemon/: the real-time loop, its threads, LCM telemetry and systemd glue.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
find_package(spdlog REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)

# LCM message types: C++ headers generated at build time.
set(CNCFNN_LCM_TYPES status_t trace_t event_t model_t health_t)
set(lcm_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes)
set(lcm_sources "")
set(lcm_headers "")
foreach(t ${CNCFNN_LCM_TYPES})
  list(APPEND lcm_sources ${CMAKE_CURRENT_SOURCE_DIR}/lcm/${t}.lcm)
  list(APPEND lcm_headers ${lcm_gen_dir}/cncfnn_lcm/${t}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${lcm_headers}
  COMMAND ${LCM_GEN} --cpp --cpp-hpath ${lcm_gen_dir} ${lcm_sources}
  DEPENDS ${lcm_sources}
  COMMENT "lcm-gen: cncfnn_lcm types")
add_custom_target(cncfnn_lcmtypes_gen DEPENDS ${lcm_headers})
add_library(cncfnn_lcmtypes INTERFACE)
# SYSTEM: lcm-gen's code for nested types compares a void* with a function
# pointer, which -Wpedantic rejects; it is generated, not ours to fix.
target_include_directories(cncfnn_lcmtypes SYSTEM INTERFACE ${lcm_gen_dir})
target_link_libraries(cncfnn_lcmtypes INTERFACE PkgConfig::LCM)
# lcm-gen 1.3.1's C++ coders type-pun doubles through integer pointers; with
# strict aliasing GCC -O3 may drop those writes (decoded doubles came out 0).
target_compile_options(cncfnn_lcmtypes INTERFACE -fno-strict-aliasing)
add_dependencies(cncfnn_lcmtypes cncfnn_lcmtypes_gen)

# Real-time building blocks (no LCM, no logging).
add_library(cncfnn_daemon_rt STATIC
  latency_histogram.cpp
  periodic_timer.cpp
  rt_loop.cpp
  rt_setup.cpp
)
cncfnn_layer(cncfnn_daemon_rt daemon)
target_link_libraries(cncfnn_daemon_rt PUBLIC cncfnn_control cncfnn_core cncfnn_hal Threads::Threads)
cncfnn_set_warnings(cncfnn_daemon_rt)

# Service side: telemetry publishing, systemd notification, the control socket.
add_library(cncfnn_daemon_service STATIC
  control_protocol.cpp
  control_server.cpp
  lcm_publisher.cpp
  limitation_log.cpp
  teach_in.cpp
  tool_table.cpp
  sd_notifier.cpp
)
cncfnn_layer(cncfnn_daemon_service daemon)
target_link_libraries(cncfnn_daemon_service PUBLIC cncfnn_daemon_rt cncfnn_control cncfnn_lcmtypes cncfnn_config
  cncfnn_model_store PkgConfig::SYSTEMD spdlog::spdlog)
cncfnn_set_warnings(cncfnn_daemon_service)

# Config structs and their strict loader.
add_library(cncfnn_daemon_config STATIC daemon_config.cpp)
cncfnn_layer(cncfnn_daemon_config daemon)
target_link_libraries(cncfnn_daemon_config PUBLIC cncfnn_control_schema cncfnn_config cncfnn_core cncfnn_hal cncfnn_hal_socketcan cncfnn_hal_linuxcnc_logic cncfnn_hal_comedi_logic cncfnn_sim_backends)
cncfnn_set_warnings(cncfnn_daemon_config)

# The one place a backend is chosen (simulated or SocketCAN).
add_library(cncfnn_daemon_backends STATIC backend_factory.cpp)
cncfnn_layer(cncfnn_daemon_backends daemon)
target_link_libraries(cncfnn_daemon_backends PUBLIC cncfnn_hal_socketcan cncfnn_hal_linuxcnc_logic cncfnn_hal_comedi_logic cncfnn_sim_backends)
# The LinuxCNC HAL component where linuxcnc-uspace-dev was found (hal/CMakeLists.txt).
if(CNCFNN_HAVE_LINUXCNC)
  target_link_libraries(cncfnn_daemon_backends PUBLIC cncfnn_hal_linuxcnc)
  target_compile_definitions(cncfnn_daemon_backends PRIVATE CNCFNN_HAVE_LINUXCNC=1)
endif()
# The comedi force source where libcomedi-dev was found (hal/CMakeLists.txt).
if(CNCFNN_HAVE_COMEDI)
  target_link_libraries(cncfnn_daemon_backends PUBLIC cncfnn_hal_comedi)
  target_compile_definitions(cncfnn_daemon_backends PRIVATE CNCFNN_HAVE_COMEDI=1)
endif()
cncfnn_set_warnings(cncfnn_daemon_backends)

# The real-time cycle: HAL -> conditioning -> supervisor -> controller -> HAL.
add_library(cncfnn_daemon_cycle STATIC daemon_cycle.cpp)
cncfnn_layer(cncfnn_daemon_cycle daemon)
target_link_libraries(cncfnn_daemon_cycle PUBLIC cncfnn_daemon_rt cncfnn_daemon_config cncfnn_control cncfnn_hal cncfnn_core)
cncfnn_set_warnings(cncfnn_daemon_cycle)

# The daemon: wiring, service loop, persistence; and the executable.
add_library(cncfnn_daemon STATIC
  bounded_stop.cpp
  config_reload.cpp
  daemon_app.cpp
  service_loop.cpp
  model_persistence.cpp
  signal_policy.cpp
  start_plan.cpp
  state_directory.cpp
  tool_models.cpp
)
cncfnn_layer(cncfnn_daemon daemon)
target_link_libraries(cncfnn_daemon PUBLIC cncfnn_daemon_cycle cncfnn_daemon_service cncfnn_model_store cncfnn_sim cncfnn_daemon_backends)
cncfnn_set_warnings(cncfnn_daemon)

add_executable(cncfnnd main.cpp)
target_link_libraries(cncfnnd PRIVATE cncfnn_daemon CLI11::CLI11)
target_compile_definitions(cncfnnd PRIVATE CNCFNN_VERSION="${PROJECT_VERSION}")
cncfnn_set_warnings(cncfnnd)
install(TARGETS cncfnnd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The LCM types as Java classes (lcm-spy decodes every field with them);
# optional: only where javac and Debian's lcm.jar are present.
find_package(Java 11 COMPONENTS Development QUIET)
find_file(LCM_JAR lcm.jar PATHS /usr/share/java NO_DEFAULT_PATH)
if(Java_FOUND AND LCM_JAR)
  set(lcm_java_dir ${CMAKE_CURRENT_BINARY_DIR}/lcm-java)
  set(lcm_jar ${CMAKE_CURRENT_BINARY_DIR}/cncfnn-lcmtypes.jar)
  add_custom_command(
    OUTPUT ${lcm_jar}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${lcm_java_dir}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${lcm_java_dir}/src ${lcm_java_dir}/classes
    COMMAND ${LCM_GEN} --java --jpath ${lcm_java_dir}/src ${lcm_sources}
    # javac takes the generated folder's files through a shell glob.
    COMMAND sh -c "'${Java_JAVAC_EXECUTABLE}' -nowarn --release 11 -cp '${LCM_JAR}' -d '${lcm_java_dir}/classes' '${lcm_java_dir}'/src/cncfnn_lcm/*.java"
    COMMAND ${Java_JAR_EXECUTABLE} cf ${lcm_jar} -C ${lcm_java_dir}/classes .
    DEPENDS ${lcm_sources}
    COMMENT "lcm-gen --java, javac: cncfnn-lcmtypes.jar")
  add_custom_target(cncfnn_lcmtypes_jar ALL DEPENDS ${lcm_jar})
  install(FILES ${lcm_jar} DESTINATION ${CMAKE_INSTALL_DATADIR}/cncfnn)
else()
  message(STATUS "cncfnn: no javac or /usr/share/java/lcm.jar: the LCM types jar is not built")
endif()
