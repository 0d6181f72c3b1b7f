# What runs on a device. firmware/player is the player itself (states, tick loop, triggers, the
# one output mapper, the sink interface); firmware/boards/linux opens a rig's devices on Linux;
# firmware/boards/cortex_m (bare-metal builds only, see the top CMakeLists) is the MCU image.

# The player: needs no backend library (it talks to output_sink and hal::input_bank only).
add_library(kr_player STATIC
    player/player.cpp
    player/player_core.cpp
    player/rig_tables_builder.cpp
    player/triggers.cpp
    player/tick_loop.cpp
    player/output_mapping.cpp
    player/audio_clock.cpp
    player/reference_line.cpp
    player/clock_follower.cpp
    player/timecode_chase.cpp
    player/group_follower.cpp
)
add_library(kr::player ALIAS kr_player)
kr_public_headers(kr_player kr/firmware/player ${CMAKE_CURRENT_SOURCE_DIR}/player)
target_link_libraries(kr_player PUBLIC kr::formats kr::hal)
kr_target_flags(kr_player)

# The Linux board: opening a rig's devices (Modbus, GPIO, sim) as the player's sinks and inputs.
add_library(kr_board_linux STATIC
    boards/linux/rig_devices.cpp
    boards/linux/simulated_device.cpp
    boards/linux/direct_sink.cpp
    boards/linux/serve_command.cpp
    boards/linux/serve_stage.cpp
    boards/linux/serve_session.cpp
    boards/linux/ha_discovery.cpp
    boards/linux/look_at.cpp
    boards/linux/shared_sound_card.cpp
    boards/linux/pca9685_sink.cpp
)
add_library(kr::board_linux ALIAS kr_board_linux)
kr_public_headers(kr_board_linux kr/firmware/boards/linux ${CMAKE_CURRENT_SOURCE_DIR}/boards/linux)
find_package(glm REQUIRED) # look_at's geometry (GLM, as the design names it)
target_link_libraries(kr_board_linux PUBLIC kr::player kr::hal_modbus kr::hal_i2c kr::hal_sim kr::hal_posix PRIVATE glm::glm)
if(KEYRIG_MODBUS)
    target_link_libraries(kr_board_linux PUBLIC kr::hal_libmodbus)
    target_compile_definitions(kr_board_linux PUBLIC KEYRIG_HAVE_MODBUS=1)
endif()
if(KEYRIG_AUDIO)
    # Timecode from a sound input (ALSA capture and libltc); keyrig serve's sound card.
    target_sources(kr_board_linux PRIVATE boards/linux/ltc_input.cpp boards/linux/serve_sound.cpp)
    target_link_libraries(kr_board_linux PUBLIC kr::hal_alsa kr::audio_file)
endif()
if(KEYRIG_GPIOD)
    target_link_libraries(kr_board_linux PUBLIC kr::hal_gpiod)
    target_compile_definitions(kr_board_linux PUBLIC KEYRIG_HAVE_GPIOD=1)
endif()
kr_target_flags(kr_board_linux)

# The MQTT link of keyrig serve (libmosquitto): its own library, so that only what serves links it.
if(KEYRIG_MQTT)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
    add_library(kr_mqtt_link STATIC boards/linux/mqtt_link.cpp)
    add_library(kr::mqtt_link ALIAS kr_mqtt_link)
    target_link_libraries(kr_mqtt_link PUBLIC kr::board_linux PRIVATE PkgConfig::MOSQUITTO)
    kr_target_flags(kr_mqtt_link)
endif()

# The tables a firmware image is built from (`keyrig compile`): the show's clip and the rig's
# player tables as C++ constants, written from the same builder the PC's player uses.
add_library(kr_firmware_tables STATIC
    tables/cpp_text.cpp
    tables/clip_writer.cpp
    tables/rig_writer.cpp
    tables/firmware_header.cpp
)
add_library(kr::firmware_tables ALIAS kr_firmware_tables)
kr_public_headers(kr_firmware_tables kr/firmware/tables ${CMAKE_CURRENT_SOURCE_DIR}/tables)
target_link_libraries(kr_firmware_tables PUBLIC kr::player kr::formats)
kr_target_flags(kr_firmware_tables)
