cmake_minimum_required(VERSION 3.25)
project(keyrig VERSION 0.1.0 DESCRIPTION "Real-time keyframe animation runtime" LANGUAGES C CXX)

# Bare-metal (Cortex-M) builds carry only the core and its dependency-free tests.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
    set(KR_BAREMETAL ON)
else()
    set(KR_BAREMETAL OFF)
endif()

include(cmake/kr_flags.cmake)

option(KR_BUILD_TESTS "Build the tests" ON)
option(KR_HOST_TOOLS "Build the host parts (hal, firmware CLI, sim, GTest suites, benchmarks)" ON)
if(KR_BAREMETAL OR CMAKE_CROSSCOMPILING)
    set(KR_HOST_TOOLS OFF)
endif()

if(KR_BUILD_TESTS)
    enable_testing()
endif()

add_subdirectory(core)
if(KR_BAREMETAL)
    add_subdirectory(firmware/baremetal)
endif()
if(KR_HOST_TOOLS)
    add_subdirectory(hal)
    add_subdirectory(firmware)
    add_subdirectory(bench)
endif()
if(KR_BUILD_TESTS)
    add_subdirectory(tests)
endif()
