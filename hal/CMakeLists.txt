# kr::hal — small frame-at-a-time hardware interfaces, and the simulated backend.
add_library(kr_hal INTERFACE)
add_library(kr::hal ALIAS kr_hal)
target_include_directories(kr_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kr_hal INTERFACE kr::core)

add_library(kr_hal_sim INTERFACE)
add_library(kr::hal_sim ALIAS kr_hal_sim)
target_include_directories(kr_hal_sim INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(kr_hal_sim INTERFACE kr::hal)

# The Modbus backend (libmodbus 3.1, Debian's libmodbus-dev).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(Threads REQUIRED)
add_library(kr_hal_modbus STATIC modbus/modbus_master.cpp modbus/modbus_output.cpp)
add_library(kr::hal_modbus ALIAS kr_hal_modbus)
target_include_directories(kr_hal_modbus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/modbus)
target_link_libraries(kr_hal_modbus PUBLIC kr::hal Threads::Threads PRIVATE PkgConfig::MODBUS)
kr_target_flags(kr_hal_modbus)

# The GPIO backend (libgpiod 1.6, Debian's libgpiod-dev).
pkg_check_modules(GPIOD REQUIRED IMPORTED_TARGET libgpiod)
add_library(kr_hal_gpiod STATIC gpiod/gpiod_lines.cpp)
add_library(kr::hal_gpiod ALIAS kr_hal_gpiod)
target_include_directories(kr_hal_gpiod PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/gpiod)
target_link_libraries(kr_hal_gpiod PUBLIC kr::hal PRIVATE PkgConfig::GPIOD)
kr_target_flags(kr_hal_gpiod)

# Linux: the monotonic clock with absolute-deadline sleep.
add_library(kr_hal_posix STATIC posix/posix_clock.cpp posix/realtime.cpp)
add_library(kr::hal_posix ALIAS kr_hal_posix)
target_include_directories(kr_hal_posix PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/posix)
target_link_libraries(kr_hal_posix PUBLIC kr::hal)
kr_target_flags(kr_hal_posix)
