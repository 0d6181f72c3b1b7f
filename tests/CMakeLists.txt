# The tests mirror the tree: core/ (and core/portable/, which also runs on every cross target),
# hal/, formats/, firmware/player/, firmware/boards/cortex_m/ (built by cross/), sim/, cli/.
# cross/ is the harness that builds the cross targets as sub-builds and runs their tests under qemu;
# without_backends/ builds and tests keyrig with KEYRIG_MODBUS=OFF and KEYRIG_GPIOD=OFF.
# Shared test helpers are included as "support/…" from every test folder.
include_directories(${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(core/portable)
if(KR_BAREMETAL)
    add_subdirectory(firmware/boards/cortex_m)
endif()
if(KR_HOST_TOOLS)
    add_subdirectory(core)
    add_subdirectory(hal)
    add_subdirectory(formats)
    add_subdirectory(firmware/player)
    add_subdirectory(firmware/boards/linux)
    add_subdirectory(sim)
    add_subdirectory(cli)
    add_subdirectory(fuzz)
    add_subdirectory(cross)
    add_subdirectory(without_backends)
endif()
