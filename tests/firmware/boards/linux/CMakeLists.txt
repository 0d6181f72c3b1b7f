# The Linux board: keyrig serve's commands, and its MQTT link against mosquitto on the loopback
# address (mosquitto and mosquitto-clients: scripts/setup test).
find_package(GTest REQUIRED)
add_executable(serve_command_test serve_command_test.cpp)
target_link_libraries(serve_command_test PRIVATE kr::board_linux GTest::gtest_main)
kr_target_flags(serve_command_test)
gtest_discover_tests(serve_command_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30)
add_executable(serve_session_test serve_session_test.cpp)
target_link_libraries(serve_session_test PRIVATE kr::board_linux GTest::gtest_main)
kr_target_flags(serve_session_test)
gtest_discover_tests(serve_session_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30)
# keyrig serve's one sound card for successive plays (no ALSA: a card of the test's own).
add_executable(shared_sound_card_test shared_sound_card_test.cpp)
target_link_libraries(shared_sound_card_test PRIVATE kr::board_linux GTest::gtest_main Threads::Threads)
kr_target_flags(shared_sound_card_test)
gtest_discover_tests(shared_sound_card_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30)
# A play on a PCA9685 (the simulated chip) against keyrig sim's words for the same show.
add_executable(pca9685_sink_test pca9685_sink_test.cpp)
target_link_libraries(pca9685_sink_test PRIVATE kr::board_linux GTest::gtest_main)
kr_target_flags(pca9685_sink_test)
gtest_discover_tests(pca9685_sink_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30)
# look_at: the geometry checked against Eigen (which the code does not use), the aim in a play.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
add_executable(look_at_test look_at_test.cpp)
target_link_libraries(look_at_test PRIVATE kr::board_linux Eigen3::Eigen GTest::gtest_main)
kr_target_flags(look_at_test)
gtest_discover_tests(look_at_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30)

if(KEYRIG_MQTT)
    add_executable(mqtt_link_test mqtt_link_test.cpp)
    target_link_libraries(mqtt_link_test PRIVATE kr::mqtt_link GTest::gtest_main)
    kr_target_flags(mqtt_link_test)
    gtest_discover_tests(mqtt_link_test TEST_PREFIX "board." DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS timing)
endif()
