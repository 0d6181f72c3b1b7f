# The keyrig command: one file per subcommand (docs/cli.md). The top floor: it may use any
# floor below, nothing uses it.
find_package(CLI11 REQUIRED)

# keyrig sample's rows, parsed from its options (a library of its own: the fuzz target takes it too).
add_library(kr_sample_schedule STATIC sample_schedule.cpp)
kr_public_headers(kr_sample_schedule kr/cli)
target_link_libraries(kr_sample_schedule PUBLIC kr::core)
kr_target_flags(kr_sample_schedule)

add_executable(keyrig
    main.cpp
    check_command.cpp
    sample_command.cpp
    compile_command.cpp
    play_command.cpp
    play_status.cpp
    sim_command.cpp
)
kr_public_headers(keyrig kr/cli)
target_link_libraries(keyrig PRIVATE kr_sample_schedule kr::formats kr::firmware_tables kr::board_linux kr::sim kr::hal_posix CLI11::CLI11)
kr_target_flags(keyrig)
if(KEYRIG_AUDIO)
    target_sources(keyrig PRIVATE jaw_command.cpp)
    target_link_libraries(keyrig PRIVATE kr::audio_file kr::hal_alsa)
    target_compile_definitions(keyrig PRIVATE KR_HAVE_AUDIO=1)
endif()
if(KEYRIG_MQTT)
    target_sources(keyrig PRIVATE serve_command.cpp)
    target_link_libraries(keyrig PRIVATE kr::mqtt_link)
    target_compile_definitions(keyrig PRIVATE KR_HAVE_MQTT=1)
endif()
