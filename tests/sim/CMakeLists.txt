# keyrig sim: actuator models, virtual-time runs, the report.
find_package(GTest REQUIRED)
add_executable(sim_test sim_test.cpp)
target_link_libraries(sim_test PRIVATE kr_sim GTest::gtest_main)
kr_target_flags(sim_test)
target_compile_definitions(sim_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
gtest_discover_tests(sim_test TEST_PREFIX "sim." DISCOVERY_TIMEOUT 30)

# No allocation per tick in a long simulated run (every heap allocation of the program counted).
add_executable(sim_alloc_test sim_alloc_test.cpp)
target_link_libraries(sim_alloc_test PRIVATE kr_sim GTest::gtest_main)
target_link_options(sim_alloc_test PRIVATE -Wl,--wrap=malloc)
kr_target_flags(sim_alloc_test)
target_compile_definitions(sim_alloc_test PRIVATE KR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples")
gtest_discover_tests(sim_alloc_test TEST_PREFIX "sim." DISCOVERY_TIMEOUT 30)

# The report in headless Chromium: no console messages, every plot present, a screenshot.
add_test(NAME sim.report_in_chromium
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/browser_check.py $<TARGET_FILE:keyrig>
                 ${PROJECT_SOURCE_DIR}/examples ${CMAKE_CURRENT_BINARY_DIR}/browser-check)
set_tests_properties(sim.report_in_chromium PROPERTIES TIMEOUT 300)

# Blender → keyrig: Blender's own fcurve.evaluate() against keyrig sample (SKIPPED without Blender).
add_test(NAME sim.blender_roundtrip
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/blender_roundtrip.py $<TARGET_FILE:keyrig>
                 ${CMAKE_CURRENT_BINARY_DIR}/blender-roundtrip)
set_tests_properties(sim.blender_roundtrip PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)

# A day of the example show (`--loop 14400`, issue 10's soak) against an hour of it: memory that
# does not grow with the run, no drift (sim_memory_test.py), and in a build without sanitizers
# (whose shadow memory counts in RSS) at most 100 MB.
if(KR_SANITIZE)
    set(kr_soak_rss_mb 0)
else()
    set(kr_soak_rss_mb 100)
endif()
add_test(NAME sim.soak_24h_memory_stays_flat
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sim_memory_test.py $<TARGET_FILE:keyrig>
                 ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
                 ${PROJECT_SOURCE_DIR}/examples/animatronic-head.rig.json 600 14400 ${kr_soak_rss_mb})
set_tests_properties(sim.soak_24h_memory_stays_flat PROPERTIES TIMEOUT 900)
