# Shared part of the bare-metal Cortex-M toolchains (arm-none-eabi-gcc + newlib-nano).
# Included by cortex-m0.cmake and cortex-m4f.cmake after they set KR_CPU_FLAGS, KR_QEMU_MACHINE
# and KR_BAREMETAL_BOARD. The CPU/ABI flags live here because they must reach every object and
# CMake's try_compile; project flags (warnings, -fno-exceptions, …) stay in cmake/kr_flags.cmake.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)
set(CMAKE_C_FLAGS_INIT "${KR_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_CXX_FLAGS_INIT "${KR_CPU_FLAGS} -ffunction-sections -fdata-sections -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${KR_CPU_FLAGS} -nostartfiles --specs=nano.specs --specs=nosys.specs -Wl,--gc-sections")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# ctest runs each image under qemu with semihosting: the image's exit code is the test result.
set(CMAKE_CROSSCOMPILING_EMULATOR
    qemu-system-arm -M ${KR_QEMU_MACHINE} -nographic -monitor none -serial none
    -semihosting-config enable=on,target=native -kernel)
