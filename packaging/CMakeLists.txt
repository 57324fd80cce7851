# packaging/: everything an installed cncfnn needs beside the binaries (config,
# unit, system user, data, docs, man pages) and the Debian package (CPack).
# docs/install.md describes the layout.

# Prefix-dependent places (/etc, the systemd unit directory) are resolved when
# installing, so `cmake --install --prefix /usr` and CPack get /etc/cncfnn.
install(CODE "set(CNCFNN_SRC \"${PROJECT_SOURCE_DIR}\")
set(CNCFNN_STAGE \"${CMAKE_CURRENT_BINARY_DIR}\")")
install(SCRIPT install_system_files.cmake)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/cncfnn/scenarios
  FILES_MATCHING PATTERN "*.yaml")

# Docs: the unit's Documentation= points at daemon.md here.
file(GLOB cncfnn_docs ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${cncfnn_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES copyright DESTINATION ${CMAKE_INSTALL_DOCDIR})
# Examples a machine's integrator copies (docs/linuxcnc.md, docs/hardware.md).
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/linuxcnc ${CMAKE_CURRENT_SOURCE_DIR}/comedi
  DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)
# Debian wants a changelog (native package: changelog.gz), compressed without a timestamp.
find_program(GZIP_EXECUTABLE gzip REQUIRED)
string(TIMESTAMP cncfnn_changelog_date "%a, %d %b %Y %H:%M:%S +0000" UTC)
configure_file(changelog.in ${CMAKE_CURRENT_BINARY_DIR}/changelog @ONLY)

# Man pages: hand-written roff in docs/man/, installed gzip -9n compressed.
set(cncfnn_man_pages cncfnnd.8 cncfnnd.yaml.5 fnnctl.1 cncfnn-sim.1 cncfnn-lcm2csv.1 cncfnn-leeteng.1
  cncfnn-robot.1 cncfnn-canpeer.1 cncfnnctl.1)
set(compressed ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz
  COMMAND ${GZIP_EXECUTABLE} -9nc ${CMAKE_CURRENT_BINARY_DIR}/changelog > ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz
  DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/changelog)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz DESTINATION ${CMAKE_INSTALL_DOCDIR})
foreach(page ${cncfnn_man_pages})
  string(REGEX MATCH "[0-9]$" section ${page})
  set(gz ${CMAKE_CURRENT_BINARY_DIR}/man/${page}.gz)
  add_custom_command(OUTPUT ${gz}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
    COMMAND ${GZIP_EXECUTABLE} -9nc ${PROJECT_SOURCE_DIR}/docs/man/${page} > ${gz}
    DEPENDS ${PROJECT_SOURCE_DIR}/docs/man/${page})
  list(APPEND compressed ${gz})
  install(FILES ${gz} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
endforeach()
add_custom_target(cncfnn_compressed_docs ALL DEPENDS ${compressed})

# The .deb: cpack -G DEB in the build folder (any configured prefix; the
# package always installs under /usr, its config under /etc/cncfnn).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cncfnn)
set(CPACK_PACKAGE_VENDOR "cncfnn")
set(CPACK_PACKAGE_CONTACT "cncfnn maintainers <maintainers@users.noreply.cncfnn.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "hard-real-time adaptive feed-rate control for CNC milling")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "cncfnnd holds the cutting force of a CNC milling machine at a reference by
commanding the feed-rate override: a fuzzy neural network (Zhou, Li and Jin)
that keeps learning online, behind a safety supervisor, in a fixed-period
real-time loop. It talks to the machine over SocketCAN or runs on an embedded
simulation, and publishes telemetry over LCM.

The package holds the daemon and its systemd unit, the tools fnnctl,
cncfnn-sim, cncfnn-lcm2csv, cncfnn-leeteng, cncfnn-robot and cncfnn-canpeer,
the materials data, example scenarios and the LCM types for lcm-spy.")
# DESTDIR staging with prefix /usr, whatever the build's own prefix: the
# install-time rules then put the config in /etc (install_system_files.cmake).
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# systemd: systemd-sysusers in postinst, and the unit's runtime.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
# linuxcnc-uspace: the linuxcnc CNC backend opens its liblinuxcnchal at run time (docs/linuxcnc.md).
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "liblcm-bin, liblcm-java, default-jre-headless, gnuplot-nox, can-utils, linuxcnc-uspace")
configure_file(debian/conffiles ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles COPYONLY)
foreach(script postinst prerm postrm)
  configure_file(debian/${script} ${CMAKE_CURRENT_BINARY_DIR}/debian/${script} COPYONLY)
endforeach()
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  ${CMAKE_CURRENT_BINARY_DIR}/debian/conffiles ${CMAKE_CURRENT_BINARY_DIR}/debian/postinst
  ${CMAKE_CURRENT_BINARY_DIR}/debian/prerm ${CMAKE_CURRENT_BINARY_DIR}/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
