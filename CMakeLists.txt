cmake_minimum_required(VERSION 3.25)
project(keyrig VERSION 0.1.0 DESCRIPTION "Real-time keyframe animation runtime" LANGUAGES C CXX)

# The floors, bottom up (each uses only those below it; hal stands beside core):
#   core/      numbers, geometry, curves, tracks, motion — no heap, no exceptions, no deps
#   hal/       hardware interfaces and backends (sim, Modbus, GPIO, POSIX)
#   formats/   the files people write: show and rig loaders, the firmware tables writer
#   firmware/  what runs on a device: the player, the Linux board, the Cortex-M board
#   sim/       virtual-time runs, simulated slaves and actuators, trace and report
#   cli/       the keyrig command

# Bare-metal (Cortex-M) builds carry only the core, its tests and the Cortex-M board.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
    set(KR_BAREMETAL ON)
else()
    set(KR_BAREMETAL OFF)
endif()

include(cmake/kr_flags.cmake)
include(cmake/kr_headers.cmake)

option(KR_BUILD_TESTS "Build the tests" ON)
option(KR_BUILD_BENCH "Build the benchmarks (Google Benchmark, GLM, Eigen)" ON)
option(KR_HOST_TOOLS "Build the host parts (hal, formats, firmware's Linux board, sim, cli, GTest suites, benchmarks)" ON)
# The optional backends: without them keyrig still builds check, sample, compile and sim.
option(KEYRIG_MODBUS "Modbus TCP/RTU devices through libmodbus (libmodbus-dev)" ON)
option(KEYRIG_GPIOD "GPIO lines through libgpiod 1.6 (libgpiod-dev)" ON)
option(KEYRIG_MQTT "keyrig serve's broker connection through libmosquitto (libmosquitto-dev)" ON)
option(KEYRIG_AUDIO "A show's soundtrack: libsndfile to read it, ALSA to play it (libsndfile1-dev, libasound2-dev)" ON)
# A cross build carries the core and its tests, unless it is the keyrig command's own (the
# package presets: KR_CROSS_CLI, with the target's libraries from Debian's multiarch packages).
option(KR_CROSS_CLI "Cross-compile the keyrig command too (needs libmodbus-dev:ARCH and so on)" OFF)
if(KR_BAREMETAL OR (CMAKE_CROSSCOMPILING AND NOT KR_CROSS_CLI))
    set(KR_HOST_TOOLS OFF)
endif()

if(KR_BUILD_TESTS)
    enable_testing()
endif()

add_subdirectory(core)
if(KR_BAREMETAL)
    add_subdirectory(firmware/boards/cortex_m)
    add_subdirectory(bench/cortex_m)
endif()
if(KR_HOST_TOOLS)
    add_subdirectory(hal)
    add_subdirectory(formats)
    add_subdirectory(firmware)
    add_subdirectory(sim)
    add_subdirectory(cli)
    include(cmake/kr_package.cmake)
    if(KR_BUILD_BENCH)
        add_subdirectory(bench)
    endif()
endif()
if(KR_BUILD_TESTS)
    add_subdirectory(tests)
elseif(KR_FUZZ AND KR_HOST_TOOLS)
    add_subdirectory(tests/fuzz)
endif()
