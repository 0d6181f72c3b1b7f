// The tiny register-level HAL of the bare-metal player, on the two boards QEMU models: the BBC
// micro:bit (nRF51822, Cortex-M0) and Arm's MPS2 AN386 (Cortex-M4F): a periodic tick (SysTick)
// and GPIO pins. A rig's GPIO line N is the board's pin N where the board has one (micro:bit:
// P0.0…P0.31, written through OUTSET/OUTCLR and read back from OUT); the MPS2 model has no
// general-purpose pins, so its lines exist only in the player's line sink.
#pragma once

#include <cstdint>

namespace kr::baremetal::board {

inline volatile std::uint32_t& reg(std::uintptr_t address) {
    return *reinterpret_cast<volatile std::uint32_t*>(address);
}

#if defined(KR_BOARD_MICROBIT)
inline constexpr std::uint32_t cpu_hz = 16'000'000;
inline constexpr const char* name = "micro:bit (nRF51822, Cortex-M0)";
inline constexpr std::uintptr_t gpio_out = 0x50000504u, gpio_outset = 0x50000508u, gpio_outclr = 0x5000050Cu,
                                gpio_dirset = 0x50000518u;
inline constexpr bool has_pin(unsigned line) { return line < 32; }
inline void pin_output(unsigned line) { reg(gpio_dirset) = 1u << line; }
inline void pin_write(unsigned line, bool on) { reg(on ? gpio_outset : gpio_outclr) = 1u << line; }
inline bool pin_read_back(unsigned line) { return (reg(gpio_out) >> line & 1u) != 0; }
#elif defined(KR_BOARD_MPS2_AN386)
inline constexpr std::uint32_t cpu_hz = 25'000'000;
inline constexpr const char* name = "MPS2 AN386 (Cortex-M4F)";
inline constexpr bool has_pin(unsigned) { return false; }
inline void pin_output(unsigned) {}
inline void pin_write(unsigned, bool) {}
inline bool pin_read_back(unsigned) { return false; }
#else
#error "define KR_BOARD_MICROBIT or KR_BOARD_MPS2_AN386"
#endif

/// SysTick at `rate_hz` from the processor clock, interrupt on (kr_systick_handler).
inline void start_tick(std::uint32_t rate_hz) {
    reg(0xE000E014u) = cpu_hz / rate_hz - 1; // SYST_RVR
    reg(0xE000E018u) = 0;                    // SYST_CVR
    reg(0xE000E010u) = 0x7u;                 // SYST_CSR: processor clock, interrupt, enable
}
inline void stop_tick() { reg(0xE000E010u) = 0; }

inline void wait_for_interrupt() { asm volatile("wfi" ::: "memory"); }

} // namespace kr::baremetal::board
