# The player's host side: show loading and the `keyrig` command line.
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)

add_library(kr_show STATIC
    show/json_positions.cpp
    show/auto_handles.cpp
    show/json_checker.cpp
    show/show_loader.cpp
    show/clip_builder.cpp
)
target_include_directories(kr_show PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/show)
target_link_libraries(kr_show PUBLIC kr::core nlohmann_json::nlohmann_json)
kr_target_flags(kr_show)

add_library(kr_rig STATIC rig/rig_loader.cpp rig/output_mapping.cpp)
target_include_directories(kr_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/rig ${PROJECT_SOURCE_DIR}/hal/modbus)
target_link_libraries(kr_rig PUBLIC kr_show kr::hal)
kr_target_flags(kr_rig)



# The player: states, safety envelope, triggers, sinks (firmware/player/).
add_library(kr_player STATIC
    player/player.cpp
    player/triggers.cpp
    player/direct_sink.cpp
    player/tick_loop.cpp
)
target_include_directories(kr_player PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/player)
target_link_libraries(kr_player PUBLIC kr_rig kr::hal kr::hal_modbus)
kr_target_flags(kr_player)

# Opening a rig's real devices (Modbus, GPIO, sim) for keyrig play.
add_library(kr_rig_devices STATIC player/rig_devices.cpp player/simulated_device.cpp)
target_link_libraries(kr_rig_devices PUBLIC kr_player kr::hal_gpiod kr::hal_sim)
kr_target_flags(kr_rig_devices)

add_executable(keyrig
    cli/main.cpp
    cli/check_command.cpp
    cli/sample_command.cpp
    cli/compile_command.cpp
    cli/play_command.cpp
    cli/sim_command.cpp
)
target_link_libraries(keyrig PRIVATE kr_show kr_rig kr_rig_devices kr_sim kr::hal_posix CLI11::CLI11)
kr_target_flags(keyrig)
