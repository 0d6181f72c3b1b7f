# keyrig without its optional backends: the whole tree configured as a sub-build with
# -DKEYRIG_MODBUS=OFF -DKEYRIG_GPIOD=OFF -DKEYRIG_AUDIO=OFF -DKEYRIG_MQTT=OFF (no libmodbus,
# libgpiod, libsndfile, libasound, libltc or libmosquitto found or linked), built, and
# its own suite run — check, sample, compile, sim, the player, the formats and the core — plus a
# check that the keyrig binary needs neither library. Part of the host suite; configure with
# -DKR_WITHOUT_BACKENDS_TEST=OFF to skip it (the sub-build itself sets it OFF).
option(KR_WITHOUT_BACKENDS_TEST "Build and test keyrig without libmodbus and libgpiod as a sub-build" ON)
if(NOT KR_WITHOUT_BACKENDS_TEST OR NOT KEYRIG_MODBUS OR NOT KEYRIG_GPIOD OR NOT KEYRIG_AUDIO OR NOT KEYRIG_MQTT)
    return()
endif()

include(ExternalProject)
set(binary_dir ${CMAKE_BINARY_DIR}/without-backends)
ExternalProject_Add(without_backends
    SOURCE_DIR ${PROJECT_SOURCE_DIR}
    BINARY_DIR ${binary_dir}
    CMAKE_GENERATOR Ninja
    CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DKEYRIG_MODBUS=OFF -DKEYRIG_GPIOD=OFF -DKEYRIG_AUDIO=OFF -DKEYRIG_MQTT=OFF -DKR_CROSS_TESTS=OFF
               -DKR_WITHOUT_BACKENDS_TEST=OFF
    BUILD_ALWAYS ON
    INSTALL_COMMAND ""
    USES_TERMINAL_BUILD ON)
# The browser and Blender checks need nothing from the backends and already run in the main build.
add_test(NAME without_backends.suite
         COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${binary_dir} --output-on-failure --no-tests=error -j2
                 -E "report_in_chromium|blender_roundtrip")
set_tests_properties(without_backends.suite PROPERTIES TIMEOUT 900)
add_test(NAME without_backends.links_neither_library
         COMMAND ${CMAKE_COMMAND} -DFILE=${binary_dir}/cli/keyrig -P ${CMAKE_CURRENT_SOURCE_DIR}/needs_no_backend.cmake)
