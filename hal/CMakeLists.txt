# kr::hal — small frame-at-a-time hardware interfaces (include/kr/hal/) and their backends.
add_library(kr_hal INTERFACE)
add_library(kr::hal ALIAS kr_hal)
target_include_directories(kr_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kr_hal INTERFACE kr::core)

# The simulated backend: virtual clock, recorded outputs, scripted inputs and faults.
add_library(kr_hal_sim INTERFACE)
add_library(kr::hal_sim ALIAS kr_hal_sim)
kr_public_headers(kr_hal_sim kr/hal/sim ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(kr_hal_sim INTERFACE kr::hal)

find_package(Threads REQUIRED)

# Modbus without a library: frames, request planning, and the I/O worker over any register link
# (the libmodbus master below, or keyrig sim's simulated slave).
add_library(kr_hal_modbus STATIC modbus/modbus_output.cpp)
add_library(kr::hal_modbus ALIAS kr_hal_modbus)
kr_public_headers(kr_hal_modbus kr/hal/modbus ${CMAKE_CURRENT_SOURCE_DIR}/modbus)
target_link_libraries(kr_hal_modbus PUBLIC kr::hal Threads::Threads)
kr_target_flags(kr_hal_modbus)

# The Modbus master on libmodbus 3.1 (Debian's libmodbus-dev): TCP and RTU links.
if(KEYRIG_MODBUS)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
    add_library(kr_hal_libmodbus STATIC libmodbus/modbus_master.cpp)
    add_library(kr::hal_libmodbus ALIAS kr_hal_libmodbus)
    kr_public_headers(kr_hal_libmodbus kr/hal/libmodbus ${CMAKE_CURRENT_SOURCE_DIR}/libmodbus)
    target_link_libraries(kr_hal_libmodbus PUBLIC kr::hal PRIVATE PkgConfig::MODBUS)
    kr_target_flags(kr_hal_libmodbus)
endif()

# The GPIO backend (libgpiod 1.6, Debian's libgpiod-dev).
if(KEYRIG_GPIOD)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
    add_library(kr_hal_gpiod STATIC gpiod/gpiod_lines.cpp)
    add_library(kr::hal_gpiod ALIAS kr_hal_gpiod)
    kr_public_headers(kr_hal_gpiod kr/hal/gpiod ${CMAKE_CURRENT_SOURCE_DIR}/gpiod)
    target_link_libraries(kr_hal_gpiod PUBLIC kr::hal PRIVATE PkgConfig::GPIOD)
    kr_target_flags(kr_hal_gpiod)
endif()

# PCA9685 PWM boards: the register encoding and the I/O worker (any i2c_register_device), and
# the chip on a Linux I2C bus through i2c-dev (the kernel's headers; no library).
add_library(kr_hal_i2c STATIC i2c/pca9685_output.cpp i2c/i2c_dev.cpp)
add_library(kr::hal_i2c ALIAS kr_hal_i2c)
kr_public_headers(kr_hal_i2c kr/hal/i2c ${CMAKE_CURRENT_SOURCE_DIR}/i2c)
target_link_libraries(kr_hal_i2c PUBLIC kr::hal Threads::Threads)
kr_target_flags(kr_hal_i2c)

# Linux: the monotonic clock with absolute-deadline sleep, real-time scheduling.
add_library(kr_hal_posix STATIC posix/posix_clock.cpp posix/realtime.cpp)
add_library(kr::hal_posix ALIAS kr_hal_posix)
kr_public_headers(kr_hal_posix kr/hal/posix ${CMAKE_CURRENT_SOURCE_DIR}/posix)
target_link_libraries(kr_hal_posix PUBLIC kr::hal)
kr_target_flags(kr_hal_posix)

# The sound card through ALSA (Debian's libasound2-dev), -DKEYRIG_AUDIO=ON (the default).
if(KEYRIG_AUDIO)
    find_package(PkgConfig REQUIRED)
    pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET alsa)
    add_library(kr_hal_alsa STATIC alsa/alsa_output.cpp alsa/alsa_capture.cpp alsa/alsa_pcm_setup.cpp)
    add_library(kr::hal_alsa ALIAS kr_hal_alsa)
    kr_public_headers(kr_hal_alsa kr/hal/alsa ${CMAKE_CURRENT_SOURCE_DIR}/alsa)
    target_link_libraries(kr_hal_alsa PUBLIC kr::hal Threads::Threads PRIVATE PkgConfig::ALSA)
    kr_target_flags(kr_hal_alsa)
endif()
