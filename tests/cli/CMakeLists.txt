# The keyrig command as a user runs it: exit codes, stdout/stderr, CSV shape; keyrig play end to
# end against a pymodbus slave (its fixture lives in tests/hal) and a kernel GPIO chip.
set(kr_backends "$<IF:$<BOOL:${KEYRIG_MODBUS}>,ON,OFF>" "$<IF:$<BOOL:${KEYRIG_GPIOD}>,ON,OFF>"
                "$<IF:$<BOOL:${KEYRIG_AUDIO}>,ON,OFF>")
add_test(NAME cli.keyrig
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:keyrig> ${PROJECT_SOURCE_DIR}/examples ${kr_backends})
set_tests_properties(cli.keyrig PROPERTIES TIMEOUT 120)

set(kr_modbus_slave ${PROJECT_SOURCE_DIR}/tests/support/modbus_slave.py)
if(KEYRIG_MODBUS)
    foreach(case curve stall)
        add_test(NAME player.play_modbus_e2e.${case}
                 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/play_modbus_e2e.py $<TARGET_FILE:keyrig>
                         ${kr_modbus_slave} ${CMAKE_CURRENT_BINARY_DIR}/e2e-${case} ${case})
        set_tests_properties(player.play_modbus_e2e.${case} PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120
                             RUN_SERIAL TRUE LABELS timing)
    endforeach()
    add_test(NAME player.play_example_rig_e2e
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/play_example_rig_e2e.py $<TARGET_FILE:keyrig>
                     ${kr_modbus_slave} ${PROJECT_SOURCE_DIR}/examples ${CMAKE_CURRENT_BINARY_DIR}/e2e-example)
    set_tests_properties(player.play_example_rig_e2e PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120 RUN_SERIAL TRUE
                         LABELS timing)
    # Faults on the bus with every frame accounted (issue 10): a proxy (TCP) and a pty relay (RTU)
    # that the test controls break the link in turns — late, garbled and exception replies, bad
    # CRCs, silence, half-open connections, the slave killed and restarted.
    foreach(link tcp rtu)
        add_test(NAME player.play_modbus_faults_e2e.${link}
                 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/play_modbus_faults_e2e.py $<TARGET_FILE:keyrig>
                         ${kr_modbus_slave} ${CMAKE_CURRENT_BINARY_DIR}/e2e-faults-${link} ${link})
        set_tests_properties(player.play_modbus_faults_e2e.${link} PROPERTIES FIXTURES_REQUIRED modbus_slave
                             TIMEOUT 180 RUN_SERIAL TRUE LABELS timing)
    endforeach()
    # The real-time soak: the example rig at 1 kHz for 10 minutes, both slaves killed every 30 s.
    # Off by default (label soak; docs/testing.md): cmake -DKR_SOAK_TESTS=ON, ctest -L soak.
    option(KR_SOAK_TESTS "Add the 10-minute real-time soak (ctest label soak)" OFF)
    if(KR_SOAK_TESTS)
        add_test(NAME player.play_soak_10min
                 COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/play_soak_e2e.py $<TARGET_FILE:keyrig>
                         ${kr_modbus_slave} ${PROJECT_SOURCE_DIR}/examples ${CMAKE_CURRENT_BINARY_DIR}/e2e-soak 10)
        set_tests_properties(player.play_soak_10min PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 1200
                             RUN_SERIAL TRUE LABELS "soak;timing")
    endif()
    # keyrig sim's simulated slave receives, tick for tick, what pymodbus logs from keyrig play.
    add_test(NAME sim.matches_pymodbus_e2e
             COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_matches_modbus_e2e.py $<TARGET_FILE:keyrig>
                     ${kr_modbus_slave} ${CMAKE_CURRENT_BINARY_DIR}/e2e-sim-vs-pymodbus)
    set_tests_properties(sim.matches_pymodbus_e2e PROPERTIES FIXTURES_REQUIRED modbus_slave TIMEOUT 120 RUN_SERIAL TRUE
                         LABELS timing)
endif()

# keyrig play against a real kernel GPIO chip (gpio-sim under qemu; fixture in tests/hal).
if(KEYRIG_GPIOD)
    add_test(NAME player.play_gpio_sim
             COMMAND ${CMAKE_COMMAND} -E env
                     "KR_GPIO_SIM_EXTRA=$<TARGET_FILE:keyrig> ${PROJECT_SOURCE_DIR}/examples/eyes-and-valve.json ${PROJECT_SOURCE_DIR}/examples/rigs/gpio-led-valve-board.json"
                     ${PROJECT_SOURCE_DIR}/tests/hal/gpio_sim/run.sh ${CMAKE_BINARY_DIR}/gpio-sim
                     ${CMAKE_CURRENT_SOURCE_DIR}/gpio_play_check.sh)
    set_tests_properties(player.play_gpio_sim PROPERTIES FIXTURES_REQUIRED gpio_sim TIMEOUT 300 LABELS "timing;qemu")
endif()

# keyrig serve as deployed: mosquitto on the loopback address and its own clients.
if(KEYRIG_MQTT)
    add_test(NAME cli.serve_mqtt
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_mqtt_test.sh $<TARGET_FILE:keyrig> ${PROJECT_SOURCE_DIR}/examples)
    set_tests_properties(cli.serve_mqtt PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE LABELS timing)
    # Two players in two network namespaces (root): synchronised starts, a follower, ptp4l.
    add_test(NAME cli.serve_sync_netns
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_sync_test.sh $<TARGET_FILE:keyrig> ${PROJECT_SOURCE_DIR}/examples)
    set_tests_properties(cli.serve_sync_netns PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS timing)
endif()

# keyrig's Debian packages (scripts/package: release builds for amd64, armhf and arm64, a few
# minutes the first time), unpacked into scratch roots and run there (armhf, arm64: qemu-user).
# The packages are built with every backend: so is the build that tests them (not the
# without-backends sub-build, which would only build the same packages again).
if(KEYRIG_MODBUS AND KEYRIG_GPIOD AND KEYRIG_MQTT AND KEYRIG_AUDIO)
    add_test(NAME cli.package_deb COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_deb_test.sh ${PROJECT_SOURCE_DIR})
    set_tests_properties(cli.package_deb PROPERTIES TIMEOUT 1200 RUN_SERIAL TRUE)
endif()
