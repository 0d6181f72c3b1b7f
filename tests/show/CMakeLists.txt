# Show files and the keyrig command line.
find_package(GTest REQUIRED)
add_executable(show_loader_test loader_test.cpp)
target_link_libraries(show_loader_test PRIVATE kr_show GTest::gtest_main)
target_compile_definitions(show_loader_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(show_loader_test)
gtest_discover_tests(show_loader_test TEST_PREFIX "show." DISCOVERY_TIMEOUT 30)

# The command line as a user runs it: exit codes, stdout/stderr, CSV shape.
add_test(NAME cli.keyrig
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:keyrig> ${PROJECT_SOURCE_DIR}/examples)
set_tests_properties(cli.keyrig PROPERTIES TIMEOUT 120)

add_executable(rig_loader_test rig_test.cpp)
target_link_libraries(rig_loader_test PRIVATE kr_rig GTest::gtest_main)
target_compile_definitions(rig_loader_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(rig_loader_test)
gtest_discover_tests(rig_loader_test TEST_PREFIX "rig." DISCOVERY_TIMEOUT 30)

add_executable(output_mapping_test output_mapping_test.cpp)
target_link_libraries(output_mapping_test PRIVATE kr_rig GTest::gtest_main)
target_compile_definitions(output_mapping_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(output_mapping_test)
gtest_discover_tests(output_mapping_test TEST_PREFIX "rig." DISCOVERY_TIMEOUT 30)

# keyrig compile → a header → sampled against the loader's clip.
set(kr_compiled_clip ${CMAKE_CURRENT_BINARY_DIR}/generated/animatronic_head_clip.hpp)
add_custom_command(OUTPUT ${kr_compiled_clip}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
    COMMAND keyrig compile ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json -o ${kr_compiled_clip}
            --namespace animatronic_head
    DEPENDS keyrig ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
    COMMENT "keyrig compile examples/animatronic-head.json")
add_executable(compiled_clip_test compiled_clip_test.cpp ${kr_compiled_clip})
target_include_directories(compiled_clip_test PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(compiled_clip_test PRIVATE kr_show GTest::gtest_main)
target_compile_definitions(compiled_clip_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(compiled_clip_test)
gtest_discover_tests(compiled_clip_test TEST_PREFIX "show." DISCOVERY_TIMEOUT 30)
