# The bare-metal player image (firmware/boards/cortex_m/player) under qemu-system-arm, against
# the host's keyrig: every output's register words and line levels tick by tick with
# `keyrig sim --numeric fixed` on the same show and rig, the samples with `keyrig sample`, the
# envelope and the maps with the rig file; and a symbol-table proof that the image has no heap.
if(NOT TARGET keyrig_player)
    return()
endif()
add_test(NAME firmware.player.matches_keyrig_sim
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_sim.py
                 ${KR_HOST_KEYRIG} ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
                 ${PROJECT_SOURCE_DIR}/examples/animatronic-head.rig.json
                 -- ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:keyrig_player>)
set_tests_properties(firmware.player.matches_keyrig_sim PROPERTIES TIMEOUT 300)
# Tables without fits (`keyrig compile --no-fits`) against `keyrig sim --no-fits`.
add_test(NAME firmware.player.no_fits_matches_keyrig_sim
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_sim.py --no-fits
                 ${KR_HOST_KEYRIG} ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
                 ${PROJECT_SOURCE_DIR}/examples/animatronic-head.rig.json
                 -- ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:keyrig_player_no_fits>)
set_tests_properties(firmware.player.no_fits_matches_keyrig_sim PROPERTIES TIMEOUT 300)
add_test(NAME firmware.player.no_heap
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DFILE=$<TARGET_FILE:keyrig_player> -P ${KR_NO_HEAP_CHECK})
