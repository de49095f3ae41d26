# Deployment: the systemd unit, the example server configuration, man pages, the backup and
# health-check scripts, and the Debian package built from all install() rules:
#   cmake --build BUILD && (cd BUILD && cpack -G DEB)     ->  BUILD/mesoshock_<version>_<arch>.deb
# See docs/deploy.md.

if(NOT TARGET mesoshock-server)
  message(STATUS "deploy: no mesoshock-server target (MESOSHOCK_BUILD_SERVICE=OFF?): no package")
  return()
endif()

# /etc is not under the installation prefix (the package's prefix is /usr), hence absolute.
set(MESOSHOCK_INSTALL_CONFDIR "/etc/mesoshock" CACHE PATH
    "directory of the example server.conf (absolute: /etc is outside the /usr prefix)")
set(MESOSHOCK_INSTALL_UNITDIR "lib/systemd/system" CACHE STRING
    "directory of the systemd unit, relative to the prefix")

install(FILES systemd/mesoshock-server.service DESTINATION ${MESOSHOCK_INSTALL_UNITDIR})
install(FILES server.conf DESTINATION ${MESOSHOCK_INSTALL_CONFDIR})
install(PROGRAMS mesoshock-backup DESTINATION ${CMAKE_INSTALL_SBINDIR})
install(PROGRAMS mesoshock-healthcheck DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/mesoshock)
if(EXISTS ${PROJECT_SOURCE_DIR}/docs/deploy.md)
  install(FILES ${PROJECT_SOURCE_DIR}/docs/deploy.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()

# Man pages, gzipped as Debian policy wants them (-n: no name or time stamp, so the package is
# reproducible). Without gzip they are installed as they are.
find_program(MESOSHOCK_GZIP gzip)
set(man_outputs "")
foreach(page mesoshock.1 mesoshock-server.8 mesoshock-backup.8)
  string(REGEX MATCH "[0-9]$" section ${page})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/man/${page})
  if(MESOSHOCK_GZIP)
    set(out ${CMAKE_CURRENT_BINARY_DIR}/man/${page}.gz)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/man
      COMMAND sh -c "'${MESOSHOCK_GZIP}' -9 -n -c '${src}' > '${out}'"
      DEPENDS ${src}
      COMMENT "Compressing man page ${page}"
      VERBATIM)
    list(APPEND man_outputs ${out})
    install(FILES ${out} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  else()
    install(FILES ${src} DESTINATION ${CMAKE_INSTALL_MANDIR}/man${section})
  endif()
endforeach()
if(man_outputs)
  add_custom_target(mesoshock_man_pages ALL DEPENDS ${man_outputs})
endif()

# ---------------------------------------------------------------------------------------------
# Debian package (CPack DEB).
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "mesoshock")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "mesoshock")
set(CPACK_PACKAGE_CONTACT "mesoshock maintainers")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "mesoshock maintainers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "particle-scale simulation of the shock compaction of metal powders")
# The extended description: CPack puts the summary first and indents these lines.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "mesoshock simulates shock waves in metal powder beds at the scale of the particles and
tells, for each run, whether the particles deformed in the quasistatic or the dynamic regime.

This package holds the job server mesoshock-server (gRPC, SQLite job queue, worker pool)
with its systemd unit, the command-line client mesoshock, and mesoshock-backup.")
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # mesoshock_<version>-<release>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_STRIP_FILES ON)
# postinst uses useradd and groupadd (package passwd: priority required, not essential).
# Figures are drawn in DejaVu Sans through fontconfig (engine/src/output/canvas.hpp).
set(mesoshock_deb_depends "passwd, fonts-dejavu-core")
find_program(MESOSHOCK_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(MESOSHOCK_DPKG_SHLIBDEPS)
  # The libraries the binaries are linked to, with the versions they need.
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  # What dpkg-shlibdeps finds on Debian 12 for the server and the client.
  string(APPEND mesoshock_deb_depends ", libc6 (>= 2.34), libstdc++6 (>= 12), libgcc-s1,"
         " libgrpc++1.51, libgrpc29, libprotobuf32, libsqlite3-0, libhdf5-103-1, libcairo2,"
         " libgomp1")
endif()
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${mesoshock_deb_depends}")
# mesoshock-backup runs sqlite3.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "sqlite3")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    "${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst;${CMAKE_CURRENT_SOURCE_DIR}/debian/prerm;${CMAKE_CURRENT_SOURCE_DIR}/debian/postrm;${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles")
# Maintainer scripts 0755, other control files 0644, whatever the checkout's modes.
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
