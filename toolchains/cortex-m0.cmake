# Cortex-M0 (ARMv6-M, no FPU, no divide instruction). Runs under qemu-system-arm -M microbit,
# QEMU's only true M0 machine: 256 KiB flash at 0, 16 KiB RAM at 0x20000000.
set(CMAKE_SYSTEM_PROCESSOR cortex-m0)
set(KR_CPU_FLAGS "-mcpu=cortex-m0 -mthumb -mfloat-abi=soft")
set(KR_QEMU_MACHINE microbit)
set(KR_BAREMETAL_BOARD microbit)
include(${CMAKE_CURRENT_LIST_DIR}/cortex-m-common.cmake)
