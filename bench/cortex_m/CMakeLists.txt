# The Cortex-M instruction-count benchmark image (bare-metal builds only): every interpolation
# kind and the example show's tick, counted under qemu-system-arm -icount shift=0 and held
# against the budgets in budgets.txt by tests/firmware/boards/cortex_m (check_insns.py).
enable_language(ASM)
if(NOT KR_SHOW_TABLES)
    return()
endif()
add_executable(keyrig_insns_bench insns_bench.cpp instruction_counter.cpp spin_loop.S ${KR_SHOW_TABLES})
add_dependencies(keyrig_insns_bench kr_show_tables)
get_filename_component(kr_tables_dir ${KR_SHOW_TABLES} DIRECTORY)
target_include_directories(keyrig_insns_bench PRIVATE ${kr_tables_dir})
string(TOUPPER "${KR_BAREMETAL_BOARD}" kr_board_upper)
target_compile_definitions(keyrig_insns_bench PRIVATE KR_BOARD_${kr_board_upper})
target_link_libraries(keyrig_insns_bench PRIVATE kr_player_portable kr::core kr_baremetal)
kr_target_flags(keyrig_insns_bench CORE)
target_link_options(keyrig_insns_bench PRIVATE
    -T${KR_LINKER_SCRIPT_DIR}/${KR_BAREMETAL_BOARD}.ld -L${KR_LINKER_SCRIPT_DIR}
    ${KR_HEAP_LINK_GUARD} -Wl,-Map=$<TARGET_FILE:keyrig_insns_bench>.map)
set_target_properties(keyrig_insns_bench PROPERTIES SUFFIX ".elf")
