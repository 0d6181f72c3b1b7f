find_package(GTest REQUIRED)
add_executable(hal_sim_test sim_test.cpp)
target_link_libraries(hal_sim_test PRIVATE kr::hal_sim GTest::gtest_main)
kr_target_flags(hal_sim_test)
gtest_discover_tests(hal_sim_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

find_package(Threads REQUIRED)
add_executable(hal_modbus_encoding_test modbus_encoding_test.cpp)
target_include_directories(hal_modbus_encoding_test PRIVATE ${PROJECT_SOURCE_DIR}/hal/modbus)
target_link_libraries(hal_modbus_encoding_test PRIVATE kr::hal GTest::gtest_main)
kr_target_flags(hal_modbus_encoding_test)
gtest_discover_tests(hal_modbus_encoding_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

add_executable(hal_mailbox_test mailbox_test.cpp)
target_link_libraries(hal_mailbox_test PRIVATE kr::hal GTest::gtest_main Threads::Threads)
kr_target_flags(hal_mailbox_test)
gtest_discover_tests(hal_mailbox_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

# Against the independent pymodbus slave (Debian python3-pymodbus) and socat ptys.
find_package(nlohmann_json 3.10 REQUIRED)
add_executable(hal_modbus_test modbus_test.cpp)
target_link_libraries(hal_modbus_test PRIVATE kr::hal_modbus GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(hal_modbus_test PRIVATE KR_MODBUS_SLAVE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/modbus_slave.py")
kr_target_flags(hal_modbus_test)
# A fixture that fails clearly when the slave's Python side is missing.
add_test(NAME hal.modbus_slave_available
         COMMAND /usr/bin/python3 -c "import pymodbus.server, pymodbus.datastore; import serial_asyncio")
set_tests_properties(hal.modbus_slave_available PROPERTIES FIXTURES_SETUP modbus_slave)
gtest_discover_tests(hal_modbus_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30
                     PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120)
