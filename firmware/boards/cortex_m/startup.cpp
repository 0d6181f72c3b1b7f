// Reset handler and vector table for keyrig's Cortex-M images (M0 and M4F).
//
// No newlib start files (-nostartfiles): the reset handler copies .data, zeroes .bss, runs the
// C++ static constructors from .init_array itself (newlib's __libc_init_array would need _init),
// calls main() and reports its result through semihosting. Faults print and exit with status
// 3 so a crashed image fails its test instead of hanging until the timeout.
#include <cstdint>

#include "kr/firmware/boards/cortex_m/semihosting.hpp"

extern "C" {
extern std::uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();
[[noreturn]] void kr_reset_handler();
}

namespace {

[[noreturn]] void fault_handler() {
    kr::baremetal::semihost_write("keyrig: HardFault or unexpected exception\n");
    kr::baremetal::semihost_exit(3);
}

void enable_fpu_if_present() {
#if defined(__ARM_FP)
    // CPACR: full access to CP10 and CP11, before the first floating-point instruction.
    volatile std::uint32_t& cpacr = *reinterpret_cast<volatile std::uint32_t*>(0xE000ED88u);
    cpacr = cpacr | (0xFu << 20);
    asm volatile("dsb\n\tisb" ::: "memory");
#endif
}

} // namespace

// An image that uses SysTick (the player's tick) defines this; the others fault if it fires.
extern "C" __attribute__((weak)) void kr_systick_handler() { fault_handler(); }

extern "C" [[noreturn]] void kr_reset_handler() {
    enable_fpu_if_present();
    const std::uint32_t* src = &_sidata;
    for (std::uint32_t* dst = &_sdata; dst < &_edata;) {
        *dst++ = *src++;
    }
    for (std::uint32_t* dst = &_sbss; dst < &_ebss;) {
        *dst++ = 0;
    }
    for (auto** ctor = __init_array_start; ctor < __init_array_end; ++ctor) {
        (**ctor)();
    }
    kr::baremetal::semihost_exit(main());
}

using vector_entry = void (*)();

// Initial stack pointer, reset, NMI, HardFault, then the ARMv7-M fault vectors (reserved on
// ARMv6-M), SVCall, PendSV, SysTick. Peripheral interrupts are not used by these images.
extern "C" __attribute__((section(".isr_vector"), used)) const vector_entry kr_vector_table[16] = {
    reinterpret_cast<vector_entry>(&_estack),
    kr_reset_handler,
    fault_handler, // NMI
    fault_handler, // HardFault
    fault_handler, // MemManage
    fault_handler, // BusFault
    fault_handler, // UsageFault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    fault_handler, // SVCall
    fault_handler, // DebugMonitor
    nullptr,
    fault_handler, // PendSV
    kr_systick_handler,
};
