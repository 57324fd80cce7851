# Hardware-in-the-loop tests over vcan (label hil). They need a kernel with
# CAN: run-in-vm.sh runs them directly on such a host, else in a throw-away
# qemu VM booting Debian's kernel. They fail loudly if that is impossible;
# CNCFNN_HIL_SKIP=1 skips them explicitly (ctest shows them as skipped).

set(CNCFNN_HIL_RUNNER ${CMAKE_CURRENT_SOURCE_DIR}/run-in-vm.sh)

# Not registered with gtest discovery: the binary cannot run on this host.
add_executable(hil_socketcan_vcan socketcan_vcan_test.cpp)
target_link_libraries(hil_socketcan_vcan PRIVATE cncfnn_hal_socketcan GTest::gtest_main)
cncfnn_layer(hil_socketcan_vcan tests)
cncfnn_set_warnings(hil_socketcan_vcan)

# cncfnn_add_hil_test(NAME COMMAND ...): one VM boot running COMMAND.
function(cncfnn_add_hil_test name)
  add_test(NAME ${name} COMMAND ${CNCFNN_HIL_RUNNER} --timeout 240 -- ${ARGN}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES LABELS hil TIMEOUT 600 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK cncfnn_hil_vm)
endfunction()

cncfnn_add_hil_test(hil.socketcan_vcan $<TARGET_FILE:hil_socketcan_vcan>)

# Against the bus peer process: closed loop with every fault kind injected,
# and the simulated machine following override commands.
add_executable(hil_canpeer_faults canpeer_faults_test.cpp)
target_link_libraries(hil_canpeer_faults PRIVATE cncfnn_hal_socketcan GTest::gtest_main)
cncfnn_layer(hil_canpeer_faults tests)
target_compile_definitions(hil_canpeer_faults PRIVATE CNCFNN_CANPEER_PATH="$<TARGET_FILE:cncfnn-canpeer>")
add_dependencies(hil_canpeer_faults cncfnn-canpeer)
cncfnn_set_warnings(hil_canpeer_faults)
cncfnn_add_hil_test(hil.canpeer $<TARGET_FILE:hil_canpeer_faults>)

# The host-with-CAN path: inside the VM the kernel has CAN, so the runner
# started there must detect it and run the command directly (unshare -n);
# both runners must pass the command's own exit status (5) back.
add_test(NAME hil.runner_host_mode
         COMMAND ${CNCFNN_HIL_RUNNER} --timeout 120 -- ${CNCFNN_HIL_RUNNER} -- sh -c "ip link show vcan0 >/dev/null && exit 5")
set_tests_properties(hil.runner_host_mode PROPERTIES LABELS hil TIMEOUT 300
                     PASS_REGULAR_EXPRESSION "mode=host .*finished rc=5 in.*mode=vm.*finished rc=5 in"
                     RESOURCE_LOCK cncfnn_hil_vm
                     SKIP_REGULAR_EXPRESSION "SKIPPED because CNCFNN_HIL_SKIP=1")

# cncfnnd itself over vcan0 against the bus peer, observed over LCM: cansend
# frames reach it, candump sees its commands, it regulates, and every fault
# kind is detected, reacted to safely, published and recovered from.
add_executable(hil_daemon_canpeer daemon_canpeer_test.cpp)
target_link_libraries(hil_daemon_canpeer PRIVATE cncfnn_daemon_config cncfnn_hal_socketcan cncfnn_core cncfnn_lcmtypes Threads::Threads
                      GTest::gtest_main)
cncfnn_layer(hil_daemon_canpeer tests)
target_compile_definitions(hil_daemon_canpeer PRIVATE CNCFNN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           CNCFNND_PATH="$<TARGET_FILE:cncfnnd>" CNCFNN_CANPEER_PATH="$<TARGET_FILE:cncfnn-canpeer>")
add_dependencies(hil_daemon_canpeer cncfnnd cncfnn-canpeer)
cncfnn_set_warnings(hil_daemon_canpeer)
cncfnn_add_hil_test(hil.daemon $<TARGET_FILE:hil_daemon_canpeer>)

# cncfnnd on the comedi force source against the kernel's comedi_test device
# (the VM loads the module with these options): the waveform it reports, and
# an overrun and a removed device each reaching the safe state.
if(CNCFNN_HAVE_COMEDI)
  set(comedi_test_amplitude_uv 4000000)
  set(comedi_test_period_us 200000)
  add_executable(hil_comedi_daemon comedi_daemon_test.cpp)
  target_link_libraries(hil_comedi_daemon PRIVATE cncfnn_daemon_config cncfnn_core cncfnn_lcmtypes Threads::Threads
                        GTest::gtest_main)
  cncfnn_layer(hil_comedi_daemon tests)
  target_compile_definitions(hil_comedi_daemon PRIVATE CNCFNN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             CNCFNND_PATH="$<TARGET_FILE:cncfnnd>"
                             CNCFNN_COMEDI_TEST_AMPLITUDE_UV=${comedi_test_amplitude_uv}.0
                             CNCFNN_COMEDI_TEST_PERIOD_US=${comedi_test_period_us}.0)
  add_dependencies(hil_comedi_daemon cncfnnd)
  cncfnn_set_warnings(hil_comedi_daemon)
  add_test(NAME hil.comedi
           COMMAND ${CNCFNN_HIL_RUNNER} --timeout 240
                   --module "comedi_test amplitude=${comedi_test_amplitude_uv} period=${comedi_test_period_us}"
                   -- $<TARGET_FILE:hil_comedi_daemon>
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(hil.comedi PROPERTIES LABELS hil TIMEOUT 600 SKIP_RETURN_CODE 77
                       RESOURCE_LOCK cncfnn_hil_vm)
else()
  add_test(NAME hil.comedi
           COMMAND sh -c "echo 'SKIPPED: built without libcomedi-dev (apt-get install libcomedi-dev, then re-run cmake)'; exit 77")
  set_tests_properties(hil.comedi PROPERTIES LABELS hil SKIP_RETURN_CODE 77)
endif()
