# Bare-metal support for Cortex-M images: start-up code, semihosting, linker scripts, and the
# helper that turns a set of portable tests into an image run under qemu-system-arm.
if(NOT KR_BAREMETAL_BOARD)
    message(FATAL_ERROR "bare-metal build without KR_BAREMETAL_BOARD: use toolchains/cortex-m0.cmake or cortex-m4f.cmake")
endif()

add_library(kr_baremetal STATIC startup.cpp semihosting.cpp)
kr_public_headers(kr_baremetal kr/firmware/boards/cortex_m)
kr_target_flags(kr_baremetal CORE)

set(KR_LINKER_SCRIPT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/ld CACHE INTERNAL "")
set(KR_NO_HEAP_CHECK ${CMAKE_CURRENT_SOURCE_DIR}/check_no_heap.cmake CACHE INTERNAL "")
set(KR_BAREMETAL_TEST_MAIN ${CMAKE_CURRENT_SOURCE_DIR}/test_main.cpp CACHE INTERNAL "")

# Any heap use fails to link: these wrapped symbols have no __wrap_ definitions.
set(KR_HEAP_LINK_GUARD
    "-Wl,--wrap=malloc,--wrap=_malloc_r,--wrap=calloc,--wrap=_calloc_r,--wrap=realloc,--wrap=_realloc_r,--wrap=_sbrk,--wrap=_Znwj,--wrap=_Znaj"
    CACHE INTERNAL "")

# kr_baremetal_image(<target>): links an executable as an image for this board — its linker
# script, no heap (KR_HEAP_LINK_GUARD), a map file, the .elf suffix — with the player's portable
# part, the core and the start-up code.
function(kr_baremetal_image target)
    string(TOUPPER "${KR_BAREMETAL_BOARD}" board_upper)
    target_compile_definitions(${target} PRIVATE KR_BOARD_${board_upper})
    target_link_libraries(${target} PRIVATE kr_player_portable kr::core kr_baremetal)
    kr_target_flags(${target} CORE)
    target_link_options(${target} PRIVATE
        -T${KR_LINKER_SCRIPT_DIR}/${KR_BAREMETAL_BOARD}.ld -L${KR_LINKER_SCRIPT_DIR}
        ${KR_HEAP_LINK_GUARD} -Wl,-Map=$<TARGET_FILE:${target}>.map)
    set_target_properties(${target} PROPERTIES SUFFIX ".elf")
endfunction()

# kr_add_baremetal_test(<name> <sources>…): an image of the portable test runner with <sources>,
# a test that runs it under qemu (pass/fail = exit status), and a test that its symbol table
# has no heap or exception allocation.
function(kr_add_baremetal_test name)
    add_executable(${name} ${ARGN} ${KR_BAREMETAL_TEST_MAIN})
    target_link_libraries(${name} PRIVATE kr::core kr_test_runner kr_baremetal)
    kr_target_flags(${name} CORE)
    target_link_options(${name} PRIVATE
        -T${KR_LINKER_SCRIPT_DIR}/${KR_BAREMETAL_BOARD}.ld -L${KR_LINKER_SCRIPT_DIR}
        ${KR_HEAP_LINK_GUARD} -Wl,-Map=$<TARGET_FILE:${name}>.map)
    set_target_properties(${name} PROPERTIES SUFFIX ".elf"
        LINK_DEPENDS "${KR_LINKER_SCRIPT_DIR}/${KR_BAREMETAL_BOARD}.ld;${KR_LINKER_SCRIPT_DIR}/sections.ld")
    add_test(NAME ${name}.qemu COMMAND ${name})
    set_tests_properties(${name}.qemu PROPERTIES TIMEOUT 120)
    add_test(NAME ${name}.no_heap
             COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DFILE=$<TARGET_FILE:${name}> -P ${KR_NO_HEAP_CHECK})
endfunction()

# The player's portable part (the tick, the mapper, the triggers) for the image, in Q16.16 only.
set(kr_player_dir ${PROJECT_SOURCE_DIR}/firmware/player)
add_library(kr_player_portable STATIC
    ${kr_player_dir}/player_core.cpp ${kr_player_dir}/output_mapping.cpp ${kr_player_dir}/triggers.cpp)
kr_public_headers(kr_player_portable kr/firmware/player ${kr_player_dir})
target_include_directories(kr_player_portable PUBLIC ${PROJECT_SOURCE_DIR}/hal/include)
target_compile_definitions(kr_player_portable PRIVATE KR_FIXED_POINT_ONLY=1)
target_link_libraries(kr_player_portable PUBLIC kr::core)
kr_target_flags(kr_player_portable CORE)

# The bare-metal player: examples/animatronic-head.json and its rig (examples/animatronic-head.rig.json)
# compiled into flash by the host's keyrig (passed in by tests/cross as KR_HOST_KEYRIG), played by
# the player's tick on SysTick, every output through its envelope and map into its device; a test
# compares what it prints under qemu with `keyrig sim --numeric fixed` tick by tick and with
# `keyrig sample --numeric fixed --raw` (tests/firmware/boards/cortex_m).
if(KR_HOST_KEYRIG)
    set(kr_show ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json)
    set(kr_rig ${PROJECT_SOURCE_DIR}/examples/animatronic-head.rig.json)
    set(kr_tables ${CMAKE_CURRENT_BINARY_DIR}/generated/show_tables.hpp)
    add_custom_command(OUTPUT ${kr_tables}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
        COMMAND ${KR_HOST_KEYRIG} compile ${kr_show} --rig ${kr_rig} -o ${kr_tables} --namespace show_tables
        DEPENDS ${KR_HOST_KEYRIG} ${kr_show} ${kr_rig}
        COMMENT "keyrig compile examples/animatronic-head.json --rig … (for ${KR_BAREMETAL_BOARD})")
    add_executable(keyrig_player player/player_main.cpp ${kr_tables})
    target_include_directories(keyrig_player PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
    kr_baremetal_image(keyrig_player)
    add_custom_target(kr_show_tables DEPENDS ${kr_tables})
    set(KR_SHOW_TABLES ${kr_tables} CACHE INTERNAL "the example show's tables, for bench/cortex_m")
    # The same player on tables without fits (`keyrig compile --no-fits`, for a flash-tight
    # part): slower, smaller; tested against `keyrig sim --no-fits`.
    set(kr_exact_dir ${CMAKE_CURRENT_BINARY_DIR}/generated/exact)
    set(kr_exact_tables ${kr_exact_dir}/show_tables.hpp)
    add_custom_command(OUTPUT ${kr_exact_tables}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${kr_exact_dir}
        COMMAND ${KR_HOST_KEYRIG} compile ${kr_show} --rig ${kr_rig} -o ${kr_exact_tables} --namespace show_tables
                --no-fits
        DEPENDS ${KR_HOST_KEYRIG} ${kr_show} ${kr_rig}
        COMMENT "keyrig compile examples/animatronic-head.json --rig … --no-fits (for ${KR_BAREMETAL_BOARD})")
    add_executable(keyrig_player_no_fits player/player_main.cpp ${kr_exact_tables})
    target_include_directories(keyrig_player_no_fits PRIVATE ${kr_exact_dir})
    kr_baremetal_image(keyrig_player_no_fits)
endif()
