# SPDX-License-Identifier: MIT
# What `apt install ./fabmark_VERSION_ARCH.deb` puts on a board, and the Debian
# package CPack builds of it (`cmake --build build/PRESET --target package`, or
# `cpack` in the build folder): the two programs, the systemd unit (installed
# disabled), the udev rule, the daemon's config (a conffile), the board profile
# (data to copy from, so not under doc/, which minimal images leave out), the README
# and copyright, the bunny the programs load. Same rules for amd64 (the
# HIL bench's emulated machine installs that package) and arm64 (the board).
include(GNUInstallDirs)

install(TARGETS fabmark fabmarkd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# Debian 12 ships units and rules under /lib (merged /usr makes it /usr/lib too).
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/fabmarkd.service DESTINATION /lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/99-fabmark.rules DESTINATION /lib/udev/rules.d)
install(FILES ${PROJECT_SOURCE_DIR}/toolchain/fabmarkd.yaml DESTINATION /etc/fabmark)
# platform/data_file.hpp: an installed program finds it at PREFIX/share/fabmark.
install(FILES ${PROJECT_SOURCE_DIR}/tests/data/bunny.ply DESTINATION ${CMAKE_INSTALL_DATADIR}/fabmark)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/toolchain/package/copyright
        DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/toolchain/board/ DESTINATION ${CMAKE_INSTALL_DATADIR}/fabmark/board)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME fabmark)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "projection mapping onto 3D-printed objects with diminishable markers")
set(CPACK_PACKAGE_DESCRIPTION "fabmarkd tracks a printed object by its IR markers with a stereo pair and \
projects the chosen texture onto it through DRM/KMS, compensating the markers away; fabmark calibrates the \
rig, places and exports the markers.")
set(CPACK_PACKAGE_CONTACT "fabmark maintainers")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)  # RelWithDebInfo's debug sections are most of fabmarkd's size
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # fabmark_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
# The library packages from the binaries' NEEDED entries (dpkg-shlibdeps), and
# passwd for postinst's groupadd.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "passwd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/toolchain/package/conffiles ${PROJECT_SOURCE_DIR}/toolchain/package/postinst
    ${PROJECT_SOURCE_DIR}/toolchain/package/prerm ${PROJECT_SOURCE_DIR}/toolchain/package/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
endif()
include(CPack)
