# tests for hal/
cncfnn_add_test(test_can_protocol SOURCES can_protocol_test.cpp LIBS cncfnn_can_protocol)
cncfnn_add_test(test_can_decoder_fuzz SOURCES can_decoder_fuzz_test.cpp LIBS cncfnn_can_protocol)
cncfnn_add_test(test_can_config SOURCES can_config_test.cpp LIBS cncfnn_hal_socketcan)
cncfnn_add_test(test_can_socketcan_logic SOURCES can_socketcan_logic_test.cpp LIBS cncfnn_hal_socketcan)

# The `linuxcnc` CNC backend: mapping and interface without LinuxCNC (unit),
# then against a real headless LinuxCNC where the backend is built.
cncfnn_add_test(test_linuxcnc_pin_mapping SOURCES linuxcnc_pin_mapping_test.cpp LIBS cncfnn_hal_linuxcnc_logic)
cncfnn_add_test(test_linuxcnc_cnc_interface
  SOURCES linuxcnc_cnc_interface_test.cpp $<TARGET_OBJECTS:cncfnn_alloc_lock_counter>
  LIBS cncfnn_hal_linuxcnc_logic ${CMAKE_DL_LIBS}
  SKIP_UNDER thread REASON "its pthread lock interposers hide every lock from TSan, which would then report false races")
if(TARGET test_linuxcnc_cnc_interface)
  set_target_properties(test_linuxcnc_cnc_interface PROPERTIES ENABLE_EXPORTS ON)
endif()
cncfnn_add_test(test_linuxcnc_force_source
  SOURCES linuxcnc_force_source_test.cpp $<TARGET_OBJECTS:cncfnn_alloc_lock_counter>
  LIBS cncfnn_hal_linuxcnc_logic ${CMAKE_DL_LIBS}
  SKIP_UNDER thread REASON "its pthread lock interposers hide every lock from TSan, which would then report false races")
if(TARGET test_linuxcnc_force_source)
  set_target_properties(test_linuxcnc_force_source PROPERTIES ENABLE_EXPORTS ON)
endif()
cncfnn_sanitizer_active(linuxcnc_under_asan address)
if(CNCFNN_HAVE_LINUXCNC AND linuxcnc_under_asan)
  # Open (docs/linuxcnc.md, "Integration test"): in 5 of 15 ASan runs on a
  # loaded 2-core host the ASan daemon's loop stopped producing cycles for
  # 5 s or more just after entering control mode (cause not found; Release:
  # every run passed), so its safe stop never ran.
  set(reason "the loop of the ASan daemon stalled for seconds in 5 of 15 runs on a loaded host, see docs/linuxcnc.md")
  foreach(t linuxcnc_integration linuxcnc_closed_loop)
    add_test(NAME ${t}.skipped_under_address
             COMMAND sh -c "echo 'skipped under address sanitizer: ${reason}'; exit 77")
    set_tests_properties(${t}.skipped_under_address PROPERTIES LABELS "integration;linuxcnc" SKIP_RETURN_CODE 77)
  endforeach()
elseif(CNCFNN_HAVE_LINUXCNC)
  add_executable(linuxcnc_pin_probe linuxcnc_pin_probe.cpp)
  target_link_libraries(linuxcnc_pin_probe PRIVATE cncfnn_hal_linuxcnc)
  cncfnn_layer(linuxcnc_pin_probe tests)
  cncfnn_set_warnings(linuxcnc_pin_probe)
  # The plant of the closed-loop test: the project's force model as a HAL
  # component (links LinuxCNC's HAL library directly: a test tool, not cncfnnd).
  find_library(LINUXCNC_HAL_LIBRARY linuxcnchal)
  add_executable(linuxcnc_force_plant linuxcnc_force_plant.cpp)
  target_include_directories(linuxcnc_force_plant SYSTEM PRIVATE ${LINUXCNC_INCLUDE_DIR})
  target_compile_definitions(linuxcnc_force_plant PRIVATE ULAPI)
  target_link_libraries(linuxcnc_force_plant PRIVATE cncfnn_sim ${LINUXCNC_HAL_LIBRARY})
  cncfnn_layer(linuxcnc_force_plant tests)
  cncfnn_set_warnings(linuxcnc_force_plant)
  # RESOURCE_LOCK: LinuxCNC's HAL shared memory has fixed keys (one instance per host).
  add_test(NAME linuxcnc_integration
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc_integration_test.sh
                   $<TARGET_FILE:cncfnnd> $<TARGET_FILE:linuxcnc_pin_probe> ${PROJECT_SOURCE_DIR})
  set_tests_properties(linuxcnc_integration PROPERTIES LABELS "integration;linuxcnc" SKIP_RETURN_CODE 77
                       TIMEOUT 180 RESOURCE_LOCK linuxcnc)
  # Closed loop: a G-code slot program, the force model fed with LinuxCNC's
  # own motion, the daemon on force-x/y/z and motion.adaptive-feed (docs/linuxcnc.md).
  add_test(NAME linuxcnc_closed_loop
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc_closed_loop_test.sh
                   $<TARGET_FILE:cncfnnd> $<TARGET_FILE:linuxcnc_force_plant> ${PROJECT_SOURCE_DIR})
  set_tests_properties(linuxcnc_closed_loop PROPERTIES LABELS "integration;linuxcnc" SKIP_RETURN_CODE 77
                       TIMEOUT 180 RESOURCE_LOCK linuxcnc)
else()
  foreach(t linuxcnc_integration linuxcnc_closed_loop)
    add_test(NAME ${t}
             COMMAND sh -c "echo 'SKIPPED: LinuxCNC is not installed (built without linuxcnc-uspace-dev: apt-get install linuxcnc-uspace linuxcnc-uspace-dev, then re-run cmake)'; exit 77")
    set_tests_properties(${t} PROPERTIES LABELS "integration;linuxcnc" SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The `comedi` force source: config messages, raw -> N and fault mapping
# without a device (unit); against comedi_test in the VM: tests/hil.
cncfnn_add_test(test_comedi_config SOURCES comedi_config_test.cpp LIBS cncfnn_hal_comedi_logic cncfnn_daemon_config)
cncfnn_add_test(test_comedi_scan_decoder
  SOURCES comedi_scan_decoder_test.cpp $<TARGET_OBJECTS:cncfnn_alloc_lock_counter>
  LIBS cncfnn_hal_comedi_logic ${CMAKE_DL_LIBS}
  SKIP_UNDER thread REASON "its pthread lock interposers hide every lock from TSan, which would then report false races")
if(TARGET test_comedi_scan_decoder)
  set_target_properties(test_comedi_scan_decoder PROPERTIES ENABLE_EXPORTS ON)
endif()
if(CNCFNN_HAVE_COMEDI)
  cncfnn_add_test(test_comedi_force_source SOURCES comedi_force_source_test.cpp LIBS cncfnn_hal_comedi cncfnn_daemon_backends)
  cncfnn_add_test(test_comedi_comedilib_agreement SOURCES comedi_comedilib_agreement_test.cpp
    LIBS cncfnn_hal_comedi_logic PkgConfig::COMEDILIB)
endif()
