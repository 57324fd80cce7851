# The Debian package end to end (installs system-wide: runs only with
# CNCFNN_PACKAGE_TEST=1, as root; skipped otherwise). RUN_SERIAL: the installed
# daemon publishes on the LCM group the daemon tests listen to.
add_test(NAME package_deb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package_deb PROPERTIES LABELS package SKIP_RETURN_CODE 77 RUN_SERIAL TRUE TIMEOUT 900)
