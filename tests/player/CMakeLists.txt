# The player on the simulated HAL, in virtual time.
find_package(GTest REQUIRED)
add_executable(player_test player_test.cpp)
target_link_libraries(player_test PRIVATE kr_player kr::hal_sim GTest::gtest_main)
kr_target_flags(player_test)
gtest_discover_tests(player_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)

# Allocation counting: the whole program's heap use, malloc included (--wrap).
add_executable(player_alloc_test player_alloc_test.cpp)
target_link_libraries(player_alloc_test PRIVATE kr_player kr::hal_sim GTest::gtest_main)
target_link_options(player_alloc_test PRIVATE -Wl,--wrap=malloc)
kr_target_flags(player_alloc_test)
gtest_discover_tests(player_alloc_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)
