# Installing keyrig (cmake --install) and its Debian package (cpack; scripts/package builds one
# for amd64, armhf and arm64). What goes where, under the prefix (/usr in the package):
#   bin/keyrig                                 the command
#   lib/systemd/system/keyrig-{serve,play}.service   units reading their options from
#   /etc/default/keyrig-{serve,play}           (conffiles: an upgrade keeps the user's)
#   share/doc/keyrig/                          README, docs/*.md, examples/ (rigs, shows, ptp)
include(GNUInstallDirs)

install(TARGETS keyrig RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# /etc under /usr (the package), else under the prefix (/usr/local/etc for a plain install).
set(KR_BIN_DIR ${CMAKE_INSTALL_FULL_BINDIR})
set(KR_SYSCONF_DIR ${CMAKE_INSTALL_FULL_SYSCONFDIR})
set(KR_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
foreach(unit keyrig-serve keyrig-play)
    configure_file(${PROJECT_SOURCE_DIR}/cli/systemd/${unit}.service.in ${PROJECT_BINARY_DIR}/systemd/${unit}.service
                   @ONLY)
    install(FILES ${PROJECT_BINARY_DIR}/systemd/${unit}.service DESTINATION lib/systemd/system)
    install(FILES ${PROJECT_SOURCE_DIR}/cli/systemd/${unit}.default DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/default
            RENAME ${unit})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR} FILES_MATCHING PATTERN "*.md")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

# The Debian package. Its architecture is the target's (the cross toolchains say arm or
# aarch64); its dependencies are found by dpkg-shlibdeps from the binary itself (for a cross
# build, in the target's multiarch libraries: libmodbus-dev:armhf and so on).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64)$")
    set(KR_DEB_ARCH amd64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
    set(KR_DEB_ARCH arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^arm")
    set(KR_DEB_ARCH armhf)
else()
    set(KR_DEB_ARCH ${CMAKE_SYSTEM_PROCESSOR})
endif()
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME keyrig)
set(CPACK_PACKAGE_VENDOR "keyrig")
set(CPACK_PACKAGE_CONTACT "keyrig developers <keyrig@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "real-time keyframe animation runtime for servos, LEDs and valves")
set(CPACK_PACKAGE_DESCRIPTION
    "keyrig plays keyframe shows on a clock and drives servos, LEDs and valves over GPIO (libgpiod) and Modbus (libmodbus), locked to a soundtrack or to SMPTE timecode, alone or served on MQTT (keyrig serve) with Home Assistant discovery.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT) # keyrig_VERSION_ARCH.deb
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE ${KR_DEB_ARCH})
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "mosquitto, linuxptp | chrony")
# The defaults files are the user's: an upgrade must not overwrite them.
file(WRITE ${PROJECT_BINARY_DIR}/debian/conffiles "/etc/default/keyrig-serve\n/etc/default/keyrig-play\n")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_BINARY_DIR}/debian/conffiles)
include(CPack)
