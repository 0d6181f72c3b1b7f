# Fuzz targets (docs/testing.md, "Fuzzing"). Each fuzz_<name>.cpp defines LLVMFuzzerTestOneInput.
#   - In a KR_FUZZ build (clang, scripts/fuzz) each becomes fuzz_<name>, a libFuzzer binary.
#   - In every test build each becomes replay_<name> (replay_main.cpp), and the suite replays
#     its seed corpus and its regressions — inputs that once broke a property — as the test
#     fuzz.replay.<name>.
set(fuzz_show ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json)
set(kr_fuzz_targets
    show_loader=kr::formats
    rig_loader=kr::player
    register_mapping=kr::player
    sample_times=kr_sample_schedule
)
if(KEYRIG_MODBUS)
    list(APPEND kr_fuzz_targets modbus_reply=kr::hal_libmodbus)
endif()

if(KR_FUZZ)
    add_custom_target(fuzz_targets)
endif()
foreach(entry IN LISTS kr_fuzz_targets)
    string(REPLACE "=" ";" parts ${entry})
    list(GET parts 0 name)
    list(GET parts 1 library)
    if(KR_FUZZ)
        set(exe fuzz_${name})
        add_executable(${exe} fuzz_${name}.cpp)
        target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
        add_dependencies(fuzz_targets ${exe})
    else()
        set(exe replay_${name})
        add_executable(${exe} fuzz_${name}.cpp replay_main.cpp)
        add_test(NAME fuzz.replay.${name}
                 COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(${exe} PRIVATE KR_FUZZ_SHOW="${fuzz_show}")
    target_link_libraries(${exe} PRIVATE ${library})
    kr_target_flags(${exe})
endforeach()
