# Show files, rig files, and the firmware tables keyrig compile writes.
find_package(GTest REQUIRED)
add_executable(show_loader_test show_loader_test.cpp)
target_link_libraries(show_loader_test PRIVATE kr::formats GTest::gtest_main)
target_compile_definitions(show_loader_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(show_loader_test)
gtest_discover_tests(show_loader_test TEST_PREFIX "show." DISCOVERY_TIMEOUT 30)

add_executable(rig_loader_test rig_loader_test.cpp)
target_link_libraries(rig_loader_test PRIVATE kr::formats GTest::gtest_main)
target_compile_definitions(rig_loader_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(rig_loader_test)
gtest_discover_tests(rig_loader_test TEST_PREFIX "rig." DISCOVERY_TIMEOUT 30)

# keyrig compile → a header → sampled against the loader's clip.
set(kr_compiled_clip ${CMAKE_CURRENT_BINARY_DIR}/generated/animatronic_head_clip.hpp)
add_custom_command(OUTPUT ${kr_compiled_clip}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
    COMMAND keyrig compile ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json -o ${kr_compiled_clip}
            --namespace animatronic_head
    DEPENDS keyrig ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
    COMMENT "keyrig compile examples/animatronic-head.json")
# …and a show of the widest eases (scaled in fixed point, Blender's swing).
set(kr_compiled_wide ${CMAKE_CURRENT_BINARY_DIR}/generated/wide_eases_clip.hpp)
add_custom_command(OUTPUT ${kr_compiled_wide}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
    COMMAND keyrig compile ${CMAKE_CURRENT_SOURCE_DIR}/shows/wide_eases.json -o ${kr_compiled_wide}
            --namespace wide_eases
    DEPENDS keyrig ${CMAKE_CURRENT_SOURCE_DIR}/shows/wide_eases.json
    COMMENT "keyrig compile tests/formats/shows/wide_eases.json")
# …and the example show without its fits (`--no-fits`, for a flash-tight part).
set(kr_compiled_exact ${CMAKE_CURRENT_BINARY_DIR}/generated/animatronic_head_exact_clip.hpp)
add_custom_command(OUTPUT ${kr_compiled_exact}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
    COMMAND keyrig compile ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json -o ${kr_compiled_exact}
            --namespace animatronic_head_exact --no-fits
    DEPENDS keyrig ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
    COMMENT "keyrig compile examples/animatronic-head.json --no-fits")
add_executable(clip_tables_test clip_tables_test.cpp ${kr_compiled_clip} ${kr_compiled_wide} ${kr_compiled_exact})
target_include_directories(clip_tables_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(clip_tables_test PRIVATE kr::formats GTest::gtest_main)
target_compile_definitions(clip_tables_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                                   KR_TEST_SHOWS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/shows")
kr_target_flags(clip_tables_test)
gtest_discover_tests(clip_tables_test TEST_PREFIX "show." DISCOVERY_TIMEOUT 30)

# "interp": "monotone" against SciPy's PchipInterpolator (an independent implementation).
add_test(NAME show.monotone_matches_scipy_pchip
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/monotone_vs_scipy.py $<TARGET_FILE:keyrig>)
set_tests_properties(show.monotone_matches_scipy_pchip PROPERTIES TIMEOUT 300)

# Loading a show near the 16 MiB limit takes a small multiple of its size (issue 10): at most
# 20 x without sanitizers (it is about 15 x), 40 x with them (20-30 x: ASan's shadow and
# redzones count in RSS; its quarantine, which would hold every freed block too, is turned off).
if(KR_SANITIZE)
    set(kr_loader_ratio 40)
else()
    set(kr_loader_ratio 20)
endif()
add_test(NAME show.loader_memory_in_proportion
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/loader_memory_test.py $<TARGET_FILE:keyrig>
                 ${kr_loader_ratio})
set_tests_properties(show.loader_memory_in_proportion PROPERTIES TIMEOUT 300
                     ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=0")

# Every show the loader accepts samples in fixed point as in double (a sweep of every
# interpolation and ease near the value bound); the others are refused at their key.
add_executable(value_range_test value_range_test.cpp)
target_link_libraries(value_range_test PRIVATE kr::formats GTest::gtest_main)
kr_target_flags(value_range_test)
gtest_discover_tests(value_range_test TEST_PREFIX "show." DISCOVERY_TIMEOUT 30)

# keyrig jaw on recordings whose sounds and silences are known (synthetic bursts, espeak-ng words).
if(KEYRIG_AUDIO)
    add_test(NAME show.jaw_from_voice
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/jaw_from_voice.py $<TARGET_FILE:keyrig>
                     ${CMAKE_CURRENT_BINARY_DIR}/jaw-work)
    set_tests_properties(show.jaw_from_voice PROPERTIES TIMEOUT 300)
endif()

add_executable(show_library_test show_library_test.cpp)
target_link_libraries(show_library_test PRIVATE kr::formats GTest::gtest_main)
target_compile_definitions(show_library_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(show_library_test)
gtest_discover_tests(show_library_test TEST_PREFIX "rig." DISCOVERY_TIMEOUT 30)
