# The Cortex-M instruction-count benchmark image (bare-metal builds only): every interpolation
# kind and the example show's tick, counted under qemu-system-arm -icount shift=0 and held
# against the budgets in budgets.txt by cross.<target>.insns (tests/cross, with
# tests/firmware/boards/cortex_m/check_insns.py).
enable_language(ASM)
if(NOT KR_SHOW_TABLES)
    return()
endif()
add_executable(keyrig_insns_bench insns_bench.cpp instruction_counter.cpp spin_loop.S ${KR_SHOW_TABLES})
add_dependencies(keyrig_insns_bench kr_show_tables)
get_filename_component(kr_tables_dir ${KR_SHOW_TABLES} DIRECTORY)
target_include_directories(keyrig_insns_bench PRIVATE ${kr_tables_dir})
kr_baremetal_image(keyrig_insns_bench)

# The same image with the tick alone, for an instruction profile of it by function
# (bench/cortex_m/profile.py): without the kinds' loading, qemu's trace stays small.
add_executable(keyrig_insns_tick_profile insns_bench.cpp instruction_counter.cpp spin_loop.S ${KR_SHOW_TABLES})
add_dependencies(keyrig_insns_tick_profile kr_show_tables)
target_compile_definitions(keyrig_insns_tick_profile PRIVATE KR_INSNS_TICK_ONLY)
target_include_directories(keyrig_insns_tick_profile PRIVATE ${kr_tables_dir})
kr_baremetal_image(keyrig_insns_tick_profile)
