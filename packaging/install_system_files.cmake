# Installs the files whose place depends on the prefix chosen at install time
# (cmake --install --prefix, or CPack's /usr): the example config, the systemd
# unit and the sysusers.d entry. As GNUInstallDirs does, prefix /usr puts the
# config in /etc; Debian 12's systemd units go to /lib/systemd/system.
# Set by the caller: CNCFNN_SRC (source tree), CNCFNN_STAGE (a build folder).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(etc_dir /etc)
  set(unit_dir /lib/systemd/system)
else()
  set(etc_dir "${CMAKE_INSTALL_PREFIX}/etc")
  set(unit_dir "${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
endif()
set(sysusers_dir "${CMAKE_INSTALL_PREFIX}/lib/sysusers.d")

file(INSTALL "${CNCFNN_SRC}/config/cncfnnd.yaml" DESTINATION "${etc_dir}/cncfnn"
  PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)

# The shipped unit names /usr/bin/cncfnnd; another prefix gets its own path.
file(READ "${CNCFNN_SRC}/systemd/cncfnnd.service" unit)
string(REPLACE "ExecStart=/usr/bin/cncfnnd" "ExecStart=${CMAKE_INSTALL_PREFIX}/bin/cncfnnd" unit "${unit}")
set(staged "${CNCFNN_STAGE}/cncfnnd.service")
file(WRITE "${staged}" "${unit}")
file(INSTALL "${staged}" DESTINATION "${unit_dir}"
  PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)

file(INSTALL DESTINATION "${sysusers_dir}" TYPE FILE RENAME cncfnn.conf
  PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ FILES "${CNCFNN_SRC}/packaging/cncfnn.sysusers")
