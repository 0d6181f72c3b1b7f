# The dependency-free core tests: the same sources on the host, on ARM Linux under qemu-user
# and on Cortex-M under qemu-system-arm (see firmware/boards/cortex_m for the start-up code).
add_library(kr_test_runner STATIC kr_test.cpp)
target_include_directories(kr_test_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
kr_target_flags(kr_test_runner CORE)

set(KR_PORTABLE_TEST_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/fixed_arith_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/fixed_math_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/geometry_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/sampler_test.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/lookahead_test.cpp
    CACHE INTERNAL "")

if(KR_BAREMETAL)
    kr_add_baremetal_test(core_portable_tests ${KR_PORTABLE_TEST_SOURCES})
else()
    add_executable(core_portable_tests ${KR_PORTABLE_TEST_SOURCES} hosted_main.cpp)
    target_link_libraries(core_portable_tests PRIVATE kr::core kr_test_runner)
    kr_target_flags(core_portable_tests CORE)
    if(KR_STATIC_TESTS)
        target_link_options(core_portable_tests PRIVATE -static)
    endif()
    add_test(NAME core.portable COMMAND core_portable_tests)
    set_tests_properties(core.portable PROPERTIES TIMEOUT 120)
endif()

if(KR_BAREMETAL)
    # The core library itself: no heap, no exceptions, and no 64-bit integer division helper
    # (__aeabi_uldivmod costs hundreds of cycles on a Cortex-M0 and has no place per sample).
    add_test(NAME core.library_no_heap_no_64bit_division
             COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DFILE=$<TARGET_FILE:kr_core> -DFORBID_DIVISION=ON
                     -P ${KR_NO_HEAP_CHECK})
endif()
