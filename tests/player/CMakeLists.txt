# The player on the simulated HAL, in virtual time.
find_package(GTest REQUIRED)
add_executable(player_test player_test.cpp)
target_link_libraries(player_test PRIVATE kr_player kr_rig_devices kr::hal_sim GTest::gtest_main)
kr_target_flags(player_test)
gtest_discover_tests(player_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)

# Allocation counting: the whole program's heap use, malloc included (--wrap).
add_executable(player_alloc_test player_alloc_test.cpp)
target_link_libraries(player_alloc_test PRIVATE kr_player kr::hal_sim GTest::gtest_main)
target_link_options(player_alloc_test PRIVATE -Wl,--wrap=malloc)
kr_target_flags(player_alloc_test)
gtest_discover_tests(player_alloc_test TEST_PREFIX "player." DISCOVERY_TIMEOUT 30)

# keyrig play end to end against the pymodbus slave (the fixture lives in tests/hal).
foreach(case curve stall)
    add_test(NAME player.play_modbus_e2e.${case}
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/play_modbus_e2e.py $<TARGET_FILE:keyrig>
                     ${PROJECT_SOURCE_DIR}/tests/hal/modbus_slave.py ${CMAKE_CURRENT_BINARY_DIR}/e2e-${case} ${case})
    set_tests_properties(player.play_modbus_e2e.${case} PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120
                         RUN_SERIAL TRUE)
endforeach()

# keyrig play against a real kernel GPIO chip (gpio-sim under qemu; fixture in tests/hal).
add_test(NAME player.play_gpio_sim
         COMMAND ${CMAKE_COMMAND} -E env
                 "KR_GPIO_SIM_EXTRA=$<TARGET_FILE:keyrig> ${PROJECT_SOURCE_DIR}/examples/eyes-and-valve.json ${PROJECT_SOURCE_DIR}/examples/rigs/gpio-led-valve-board.json"
                 ${PROJECT_SOURCE_DIR}/tests/hal/gpio_sim/run.sh ${CMAKE_BINARY_DIR}/gpio-sim
                 ${CMAKE_CURRENT_SOURCE_DIR}/gpio_play_check.sh)
set_tests_properties(player.play_gpio_sim PROPERTIES FIXTURES_REQUIRED gpio_sim TIMEOUT 300)
add_test(NAME player.play_example_rig_e2e
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/play_example_rig_e2e.py $<TARGET_FILE:keyrig>
                 ${PROJECT_SOURCE_DIR}/tests/hal/modbus_slave.py ${PROJECT_SOURCE_DIR}/examples ${CMAKE_CURRENT_BINARY_DIR}/e2e-example)
set_tests_properties(player.play_example_rig_e2e PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120 RUN_SERIAL TRUE)
