# keyrig sim: actuator models, virtual-time runs, the report.
find_package(GTest REQUIRED)
add_executable(sim_test sim_test.cpp)
target_link_libraries(sim_test PRIVATE kr_sim GTest::gtest_main)
kr_target_flags(sim_test)
gtest_discover_tests(sim_test TEST_PREFIX "sim." DISCOVERY_TIMEOUT 30)
