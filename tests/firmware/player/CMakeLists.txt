# The player on the simulated HAL, in virtual time, and the one output mapper it drives through.
find_package(GTest REQUIRED)
add_executable(player_test player_test.cpp)
target_link_libraries(player_test PRIVATE kr::player kr::board_linux kr::hal_sim GTest::gtest_main)
kr_target_flags(player_test)
gtest_discover_tests(player_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)

# Allocation counting: the whole program's heap use, malloc included (--wrap).
add_executable(player_alloc_test player_alloc_test.cpp)
target_link_libraries(player_alloc_test PRIVATE kr::player kr::hal_sim GTest::gtest_main)
target_link_options(player_alloc_test PRIVATE -Wl,--wrap=malloc)
kr_target_flags(player_alloc_test)
gtest_discover_tests(player_alloc_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)

add_executable(output_mapping_test output_mapping_test.cpp)
target_link_libraries(output_mapping_test PRIVATE kr::player GTest::gtest_main)
target_compile_definitions(output_mapping_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
kr_target_flags(output_mapping_test)
gtest_discover_tests(output_mapping_test TEST_PREFIX "rig." DISCOVERY_TIMEOUT 30)

# The show clock locked to a (simulated) sound card.
add_executable(audio_clock_test audio_clock_test.cpp)
target_link_libraries(audio_clock_test PRIVATE kr::player kr::board_linux kr::hal_sim GTest::gtest_main)
kr_target_flags(audio_clock_test)
gtest_discover_tests(audio_clock_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)

# Chasing LTC that libltc encodes (a source 0.1 % fast, a dropout, a jump).
if(KEYRIG_AUDIO)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(LTC REQUIRED IMPORTED_TARGET ltc)
    add_executable(timecode_chase_test timecode_chase_test.cpp)
    target_link_libraries(timecode_chase_test PRIVATE kr::player kr::board_linux kr::hal_sim kr::audio_file PkgConfig::LTC
                                              GTest::gtest_main)
    kr_target_flags(timecode_chase_test)
    gtest_discover_tests(timecode_chase_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)
endif()

# A play following its group's master (keyrig serve --follow): positions late and out of step.
add_executable(group_follower_test group_follower_test.cpp)
target_link_libraries(group_follower_test PRIVATE kr::player GTest::gtest_main)
kr_target_flags(group_follower_test)
gtest_discover_tests(group_follower_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)
