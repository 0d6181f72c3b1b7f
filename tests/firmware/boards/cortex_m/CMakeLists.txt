# The bare-metal player image (firmware/boards/cortex_m/player) under qemu-system-arm, against
# the host's keyrig: samples word for word with `keyrig sample`, the envelope with the rig and
# `keyrig sim`; and a symbol-table proof that the image has no heap.
if(NOT TARGET keyrig_player)
    return()
endif()
add_test(NAME firmware.player.matches_keyrig_sample
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/compare_with_sample.py
                 ${KR_HOST_KEYRIG} ${PROJECT_SOURCE_DIR}/examples/animatronic-head.json
                 ${PROJECT_SOURCE_DIR}/examples/animatronic-head.bench.rig.json
                 -- ${CMAKE_CROSSCOMPILING_EMULATOR} $<TARGET_FILE:keyrig_player>)
set_tests_properties(firmware.player.matches_keyrig_sample PROPERTIES TIMEOUT 120)
add_test(NAME firmware.player.no_heap
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DFILE=$<TARGET_FILE:keyrig_player> -P ${KR_NO_HEAP_CHECK})
