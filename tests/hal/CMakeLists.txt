find_package(GTest REQUIRED)
add_executable(hal_sim_test sim_test.cpp)
target_link_libraries(hal_sim_test PRIVATE kr::hal_sim GTest::gtest_main)
kr_target_flags(hal_sim_test)
gtest_discover_tests(hal_sim_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

find_package(Threads REQUIRED)
# The PCA9685 backend against the simulated chip (the data sheet's behaviour).
add_executable(hal_pca9685_test pca9685_test.cpp)
target_link_libraries(hal_pca9685_test PRIVATE kr::hal_i2c kr::hal_sim GTest::gtest_main)
kr_target_flags(hal_pca9685_test)
gtest_discover_tests(hal_pca9685_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

add_executable(hal_modbus_encoding_test modbus_encoding_test.cpp)
target_link_libraries(hal_modbus_encoding_test PRIVATE kr::hal_modbus GTest::gtest_main)
kr_target_flags(hal_modbus_encoding_test)
gtest_discover_tests(hal_modbus_encoding_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

add_executable(hal_mailbox_test mailbox_test.cpp)
target_link_libraries(hal_mailbox_test PRIVATE kr::hal GTest::gtest_main Threads::Threads)
kr_target_flags(hal_mailbox_test)
gtest_discover_tests(hal_mailbox_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30)

if(KEYRIG_MODBUS)
# Against the independent pymodbus slave (Debian python3-pymodbus) and socat ptys.
find_package(nlohmann_json 3.10 REQUIRED)
add_executable(hal_modbus_test modbus_test.cpp)
target_link_libraries(hal_modbus_test PRIVATE kr::hal_modbus kr::hal_libmodbus kr::hal_posix GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(hal_modbus_test PRIVATE KR_MODBUS_SLAVE_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/modbus_slave.py")
kr_target_flags(hal_modbus_test)
# A fixture that fails clearly when the slave's Python side is missing.
add_test(NAME hal.modbus_slave_available
         COMMAND /usr/bin/python3 -c "import pymodbus.server, pymodbus.datastore; import serial_asyncio")
set_tests_properties(hal.modbus_slave_available PROPERTIES FIXTURES_SETUP modbus_slave)
gtest_discover_tests(hal_modbus_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30
                     PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120 LABELS timing)
# Modbus RTU at line rate (bench/rtu_line): keyrig play at 1 kHz through a pty relay paced at
# 115200 baud to the pymodbus slave, 10 s each, without and with the spec's 1.75 ms frame gap.
# They fail on properties (every reply, whole writes, no error, the pacing, the gap kept) and
# print the writes per second against the byte-time bound as `rtu-line:` lines.
if(TARGET paced_pty_relay)
    foreach(gap 0 1750)
        add_test(NAME bench.rtu_line.frame_gap_${gap}
                 COMMAND bash ${PROJECT_SOURCE_DIR}/bench/rtu_line/rtu_line_bench.sh 10 $<TARGET_FILE:keyrig>
                         $<TARGET_FILE:paced_pty_relay> ${gap})
        set_tests_properties(bench.rtu_line.frame_gap_${gap} PROPERTIES ENVIRONMENT RTU_LINE_CHECK=1 LABELS "bench;timing"
                             FIXTURES_REQUIRED modbus_slave TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
    endforeach()
endif()
endif()

# Debian's kernel and a busybox initramfs for qemu (the gpio-sim module built beside them):
# the guest the GPIO and the ALSA tests boot.
set(KR_GPIO_SIM_DIR ${CMAKE_BINARY_DIR}/gpio-sim)
if(KEYRIG_GPIOD OR KEYRIG_AUDIO)
add_test(NAME hal.gpio_sim.prepare
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gpio_sim/prepare.sh ${KR_GPIO_SIM_DIR})
set_tests_properties(hal.gpio_sim.prepare PROPERTIES FIXTURES_SETUP gpio_sim TIMEOUT 900)
endif()

if(KEYRIG_AUDIO)
# The show clock locked to a real ALSA card: snd-aloop in that kernel, its clock shifted by
# +1000, 0 and −1000 ppm, 120 s each (about 7 minutes); it prints the audio-lock: lines.
add_executable(audio_lock_run aloop/audio_lock_run.cpp)
target_link_libraries(audio_lock_run PRIVATE kr::player kr::hal_alsa kr::hal_posix)
kr_target_flags(audio_lock_run)
add_test(NAME hal.alsa.audio_lock_aloop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/aloop/run.sh ${KR_GPIO_SIM_DIR} lock $<TARGET_FILE:audio_lock_run> 120)
set_tests_properties(hal.alsa.audio_lock_aloop PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 900 RUN_SERIAL TRUE)
# SMPTE LTC chased on that card: libltc timecode (0.1 % fast, a dropout, a jump) played into
# the loopback and chased from its capture side.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LTC REQUIRED IMPORTED_TARGET ltc)
add_executable(ltc_chase_run aloop/ltc_chase_run.cpp)
target_link_libraries(ltc_chase_run PRIVATE kr::board_linux kr::hal_alsa kr::hal_posix PkgConfig::LTC)
kr_target_flags(ltc_chase_run)
add_test(NAME hal.alsa.ltc_chase_aloop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/aloop/run.sh ${KR_GPIO_SIM_DIR} ltc $<TARGET_FILE:ltc_chase_run> 40)
set_tests_properties(hal.alsa.ltc_chase_aloop PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 600 RUN_SERIAL TRUE)
# keyrig play itself with a show's audio on that card (0.1 % fast): it plays, locks, ends.
add_test(NAME player.play_audio_aloop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/aloop/run.sh ${KR_GPIO_SIM_DIR} play $<TARGET_FILE:keyrig>
                 ${CMAKE_CURRENT_SOURCE_DIR}/aloop/jaw-to-a-tone.json ${CMAKE_CURRENT_SOURCE_DIR}/aloop/sim-jaw.rig.json)
set_tests_properties(player.play_audio_aloop PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 300 RUN_SERIAL TRUE)
# keyrig play --clock ltc itself, chasing the timecode ltc_chase_run plays into that card: it
# waits, locks, freewheels the dropout, relocates on the jump, and stops when the timecode does.
add_test(NAME player.play_ltc_aloop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/aloop/run.sh ${KR_GPIO_SIM_DIR} ltc-play $<TARGET_FILE:keyrig>
                 $<TARGET_FILE:ltc_chase_run> ${CMAKE_CURRENT_SOURCE_DIR}/aloop/timecode-show.json
                 ${CMAKE_CURRENT_SOURCE_DIR}/aloop/sim-jaw.rig.json)
set_tests_properties(player.play_ltc_aloop PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 400 RUN_SERIAL TRUE)
# keyrig serve's one card for successive plays, with mosquitto in the guest: two shows with
# sound and one without, one after another; the card's capture side holds each play's own
# tone, once, in order; the plays with sound lead the group's positions, locked to the card.
if(KEYRIG_MQTT)
add_test(NAME cli.serve_audio_aloop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/aloop/run.sh ${KR_GPIO_SIM_DIR} serve $<TARGET_FILE:keyrig>
                 ${CMAKE_CURRENT_SOURCE_DIR}/aloop/serve-shows ${CMAKE_CURRENT_SOURCE_DIR}/aloop/sim-jaw.rig.json)
set_tests_properties(cli.serve_audio_aloop PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 400 RUN_SERIAL TRUE)
endif()
endif()

if(KEYRIG_MQTT AND (KEYRIG_GPIOD OR KEYRIG_AUDIO)) # the guest is gpio_sim's (its fixture)
# A PCA9685 on a real kernel I2C adapter: i2c-stub in that kernel, keyrig play on the example
# PCA9685 rig (only its bus changed), the registers read back with i2c-tools against keyrig
# sim's words; a brown-out mid-show; keyrig serve's e-stop "off".
add_test(NAME player.play_pca9685_i2c_stub
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/i2c_stub/run.sh ${KR_GPIO_SIM_DIR} $<TARGET_FILE:keyrig>
                 ${PROJECT_SOURCE_DIR}/examples/rigs/pca9685-head.rig.json ${CMAKE_CURRENT_SOURCE_DIR}/i2c_stub/plateaus.json)
set_tests_properties(player.play_pca9685_i2c_stub PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 400 RUN_SERIAL TRUE)
endif()

if(KEYRIG_GPIOD)
# libgpiod against a real kernel GPIO chip (gpio-sim) under qemu-system-x86_64.
add_executable(hal_gpiod_sim_test gpiod_sim_test.cpp)
target_link_libraries(hal_gpiod_sim_test PRIVATE kr::hal_gpiod GTest::gtest_main)
kr_target_flags(hal_gpiod_sim_test)
add_test(NAME hal.gpiod.kernel_gpio_sim
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gpio_sim/run.sh ${KR_GPIO_SIM_DIR} $<TARGET_FILE:hal_gpiod_sim_test>)
set_tests_properties(hal.gpiod.kernel_gpio_sim PROPERTIES LABELS "timing;qemu" FIXTURES_REQUIRED gpio_sim TIMEOUT 300)
endif()

add_executable(hal_posix_clock_test posix_clock_test.cpp)
target_link_libraries(hal_posix_clock_test PRIVATE kr::hal_posix GTest::gtest_main)
kr_target_flags(hal_posix_clock_test)
gtest_discover_tests(hal_posix_clock_test TEST_PREFIX "hal." DISCOVERY_TIMEOUT 30 PROPERTIES LABELS timing)
