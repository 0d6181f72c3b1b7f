// The tiny register-level HAL of the bare-metal player: a periodic tick (SysTick), one servo
// pulse width (a timer's compare register, as a PWM output would use it) and one digital output
// (a GPIO line), on the two boards QEMU models: the BBC micro:bit (nRF51822, Cortex-M0) and
// Arm's MPS2 AN386 (Cortex-M4F). Every output is written to the real (emulated) peripheral
// register and read back from it.
#pragma once

#include <cstdint>

namespace kr::baremetal::board {

inline volatile std::uint32_t& reg(std::uintptr_t address) {
    return *reinterpret_cast<volatile std::uint32_t*>(address);
}

#if defined(KR_BOARD_MICROBIT)
inline constexpr std::uint32_t cpu_hz = 16'000'000;
// nRF51 TIMER0: CC[0] holds the pulse width (µs at a 1 MHz timer clock).
inline constexpr std::uintptr_t servo_register = 0x40008000u + 0x540u;
// nRF51 GPIO: pin 13 (a column of the micro:bit's LED matrix).
inline constexpr std::uintptr_t gpio_out = 0x50000504u, gpio_outset = 0x50000508u, gpio_outclr = 0x5000050Cu,
                                gpio_dirset = 0x50000518u;
inline constexpr std::uint32_t line_bit = 1u << 13;
inline void digital_init() { reg(gpio_dirset) = line_bit; }
inline void digital_write(bool on) { reg(on ? gpio_outset : gpio_outclr) = line_bit; }
inline bool digital_read_back() { return (reg(gpio_out) & line_bit) != 0; }
#elif defined(KR_BOARD_MPS2_AN386)
inline constexpr std::uint32_t cpu_hz = 25'000'000;
// CMSDK APB timer 0: RELOAD holds the pulse width (the period register a PWM would use).
inline constexpr std::uintptr_t servo_register = 0x40000000u + 0x8u;
// FPGA I/O: LED0 register, bit 0.
inline constexpr std::uintptr_t fpgaio_led = 0x40028000u;
inline void digital_init() {}
inline void digital_write(bool on) { reg(fpgaio_led) = (reg(fpgaio_led) & ~1u) | (on ? 1u : 0u); }
inline bool digital_read_back() { return (reg(fpgaio_led) & 1u) != 0; }
#else
#error "define KR_BOARD_MICROBIT or KR_BOARD_MPS2_AN386"
#endif

inline void servo_write(std::uint32_t pulse_us) { reg(servo_register) = pulse_us; }
inline std::uint32_t servo_read_back() { return reg(servo_register); }

/// SysTick at `rate_hz` from the processor clock, interrupt on (kr_systick_handler).
inline void start_tick(std::uint32_t rate_hz) {
    reg(0xE000E014u) = cpu_hz / rate_hz - 1; // SYST_RVR
    reg(0xE000E018u) = 0;                    // SYST_CVR
    reg(0xE000E010u) = 0x7u;                 // SYST_CSR: processor clock, interrupt, enable
}
inline void stop_tick() { reg(0xE000E010u) = 0; }

inline void wait_for_interrupt() { asm volatile("wfi" ::: "memory"); }

} // namespace kr::baremetal::board
