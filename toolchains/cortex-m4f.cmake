# Cortex-M4F (ARMv7E-M with single-precision FPU). Runs under qemu-system-arm -M mps2-an386:
# 4 MiB SSRAM at 0 (code), 4 MiB at 0x20000000 (data).
set(CMAKE_SYSTEM_PROCESSOR cortex-m4)
set(KR_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
set(KR_QEMU_MACHINE mps2-an386)
set(KR_BAREMETAL_BOARD mps2_an386)
include(${CMAKE_CURRENT_LIST_DIR}/cortex-m-common.cmake)
