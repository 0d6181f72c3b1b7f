# For the ARM Linux toolchains (KR_MULTIARCH: their Debian multiarch triple). The keyrig command
# itself (KR_CROSS_CLI: the package presets) links the target's libraries from Debian's multiarch
# packages (libmodbus-dev:armhf and the rest; scripts/setup installs them) in
# /usr/lib/${KR_MULTIARCH}, found through that architecture's pkg-config. The core's cross
# builds leave them alone.
if(KR_CROSS_CLI)
    set(CMAKE_LIBRARY_ARCHITECTURE ${KR_MULTIARCH})
    list(APPEND CMAKE_FIND_ROOT_PATH /)
    set(PKG_CONFIG_EXECUTABLE /usr/bin/${KR_MULTIARCH}-pkg-config)
    set(CMAKE_TRY_COMPILE_PLATFORM_VARIABLES KR_CROSS_CLI)
endif()
