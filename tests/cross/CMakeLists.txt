# The core's portable tests on every cross target, inside the host's ctest run: each target is
# configured and built with its toolchain file as a sub-build (ExternalProject, rebuilt with the
# host build), and one host test runs that sub-build's own ctest, whose tests execute the images
# under qemu-system-arm (Cortex-M0, Cortex-M4F) or qemu-user (armhf, arm64).
option(KR_CROSS_TESTS "Build and run the core tests for the cross targets under qemu" ON)
if(NOT KR_CROSS_TESTS)
    return()
endif()

include(ExternalProject)

# target name, toolchain file, compiler and emulator it needs
set(kr_cross_targets
    "cortex-m0|cortex-m0.cmake|arm-none-eabi-g++|qemu-system-arm"
    "cortex-m4f|cortex-m4f.cmake|arm-none-eabi-g++|qemu-system-arm"
    "armhf|arm-linux-gnueabihf.cmake|arm-linux-gnueabihf-g++|qemu-arm"
    "arm64|aarch64-linux-gnu.cmake|aarch64-linux-gnu-g++|qemu-aarch64"
)

foreach(entry IN LISTS kr_cross_targets)
    string(REPLACE "|" ";" fields "${entry}")
    list(GET fields 0 target)
    list(GET fields 1 toolchain)
    list(GET fields 2 compiler)
    list(GET fields 3 emulator)
    foreach(tool IN ITEMS ${compiler} ${emulator})
        find_program(kr_found_${tool} ${tool})
        if(NOT kr_found_${tool})
            message(FATAL_ERROR "KR_CROSS_TESTS needs ${tool} for ${target}. Run scripts/setup "
                                "(or configure with -DKR_CROSS_TESTS=OFF to skip the cross targets).")
        endif()
    endforeach()
    set(binary_dir ${CMAKE_BINARY_DIR}/cross/${target})
    ExternalProject_Add(cross_${target}
        SOURCE_DIR ${PROJECT_SOURCE_DIR}
        BINARY_DIR ${binary_dir}
        CMAKE_GENERATOR Ninja
        CMAKE_ARGS -DCMAKE_TOOLCHAIN_FILE=${PROJECT_SOURCE_DIR}/toolchains/${toolchain}
                   -DCMAKE_BUILD_TYPE=MinSizeRel
                   -DKR_HOST_KEYRIG=$<TARGET_FILE:keyrig>
        DEPENDS keyrig
        BUILD_ALWAYS ON
        INSTALL_COMMAND ""
        USES_TERMINAL_BUILD ON)
    add_test(NAME cross.${target}
             COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${binary_dir} --output-on-failure --no-tests=error)
    set_tests_properties(cross.${target} PROPERTIES TIMEOUT 600)
endforeach()

# The instruction-count benchmark image of each bare-metal target (bench/cortex_m), run here
# rather than in the sub-build's ctest so its figures are in this suite's log: every
# `insns KIND NUMERIC TARGET N` against bench/cortex_m/budgets.txt.
foreach(entry IN ITEMS "cortex-m0|microbit" "cortex-m4f|mps2-an386")
    string(REPLACE "|" ";" fields "${entry}")
    list(GET fields 0 target)
    list(GET fields 1 machine)
    add_test(NAME cross.${target}.insns
             COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/firmware/boards/cortex_m/check_insns.py
                     ${PROJECT_SOURCE_DIR}/bench/cortex_m/budgets.txt ${target} --
                     qemu-system-arm -M ${machine} -nographic -monitor none -serial none
                     -semihosting-config enable=on,target=native
                     -kernel ${CMAKE_BINARY_DIR}/cross/${target}/bench/cortex_m/keyrig_insns_bench.elf)
    set_tests_properties(cross.${target}.insns PROPERTIES TIMEOUT 900 LABELS bench)
endforeach()
