# kr::formats — the files people write: JSON machinery (json/), show files (show/), rig files
# (rig/). (The constant tables `keyrig compile` writes are the firmware's: firmware/tables/.)
# Host side: nlohmann-json, exceptions allowed inside, clean diagnostics outside.
find_package(nlohmann_json 3.10 REQUIRED)

add_library(kr_formats STATIC
    json/json_positions.cpp
    json/json_checker.cpp
    show/auto_handles.cpp
    show/show_loader.cpp
    show/clip_builder.cpp
    show/curve_checks.cpp
    show/value_range.cpp
    audio/jaw_from_voice.cpp
    rig/rig_loader.cpp
    rig/show_library.cpp
)
add_library(kr::formats ALIAS kr_formats)
kr_public_headers(kr_formats kr/formats)
target_link_libraries(kr_formats PUBLIC kr::core kr::hal nlohmann_json::nlohmann_json)
kr_target_flags(kr_formats)

# The show's audio, read with libsndfile, and SMPTE timecode read with libltc
# (-DKEYRIG_AUDIO=ON, the default).
if(KEYRIG_AUDIO)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
    pkg_check_modules(LTC REQUIRED IMPORTED_TARGET ltc)
    add_library(kr_audio_file STATIC audio/audio_file.cpp audio/soundtrack_stream.cpp audio/ltc_reader.cpp)
    add_library(kr::audio_file ALIAS kr_audio_file)
    target_link_libraries(kr_audio_file PUBLIC kr::formats PRIVATE PkgConfig::SNDFILE PkgConfig::LTC)
    kr_target_flags(kr_audio_file)
endif()
