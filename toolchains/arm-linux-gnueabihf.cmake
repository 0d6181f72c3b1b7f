# 32-bit ARM Linux (armhf, e.g. Raspberry Pi OS 32-bit), Debian's crossbuild-essential-armhf.
# Tests run under qemu-user. Test programs link statically (KR_STATIC_TESTS): once Debian's
# multiarch libc6:armhf is installed, `qemu-arm -L /usr/arm-linux-gnueabihf` crashes, and a
# static binary needs no library path at all.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm)
set(KR_STATIC_TESTS ON)
set(KR_MULTIARCH arm-linux-gnueabihf)
include(${CMAKE_CURRENT_LIST_DIR}/debian-multiarch.cmake)
