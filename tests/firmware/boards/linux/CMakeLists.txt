# The Linux board's MQTT link against mosquitto on the loopback address (mosquitto and
# mosquitto-clients: scripts/setup test).
if(KEYRIG_MQTT)
    find_package(GTest REQUIRED)
    add_executable(mqtt_link_test mqtt_link_test.cpp)
    target_link_libraries(mqtt_link_test PRIVATE kr::mqtt_link GTest::gtest_main)
    kr_target_flags(mqtt_link_test)
    gtest_discover_tests(mqtt_link_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endif()
