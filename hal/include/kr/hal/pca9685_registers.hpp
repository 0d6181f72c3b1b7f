// The PCA9685's registers and how a channel's word becomes its four LEDn bytes (NXP data sheet,
// rev. 4, §7.3). A channel's output goes high at its ON count and low at its OFF count of the
// 4096 in a period; bit 4 of LEDn_ON_H makes it fully on, bit 4 of LEDn_OFF_H fully off (which
// wins over full on). keyrig always turns a channel on at count 0, so its word is its OFF count.
#pragma once

#include <array>
#include <cstdint>

#include "kr/hal/pca9685_timing.hpp"

namespace kr::hal::pca9685 {

inline constexpr std::uint8_t mode1 = 0x00;
inline constexpr std::uint8_t mode2 = 0x01;
inline constexpr std::uint8_t led0_on_l = 0x06; ///< channel n at 0x06 + 4n: ON_L, ON_H, OFF_L, OFF_H
inline constexpr std::uint8_t all_led_on_l = 0xfa;
inline constexpr std::uint8_t pre_scale = 0xfe;

inline constexpr std::uint8_t mode1_restart = 0x80;
inline constexpr std::uint8_t mode1_extclk = 0x40;
inline constexpr std::uint8_t mode1_ai = 0x20; ///< register auto-increment (block writes need it)
inline constexpr std::uint8_t mode1_sleep = 0x10;
inline constexpr std::uint8_t mode1_allcall = 0x01;
inline constexpr std::uint8_t mode2_invrt = 0x10;
inline constexpr std::uint8_t mode2_outdrv = 0x04; ///< totem-pole outputs (servo signal inputs, LED drivers)

/// MODE1 as keyrig runs the chip: awake, auto-increment, not answering the All Call address.
inline constexpr std::uint8_t mode1_running = mode1_ai;
/// MODE1 at power-up (the data sheet's reset value): asleep, All Call on. A board that browned
/// out reads this, and has forgotten its prescale.
inline constexpr std::uint8_t mode1_power_on = mode1_sleep | mode1_allcall;
inline constexpr std::uint8_t pre_scale_power_on = 0x1e;

inline constexpr int channels = 16;

/// What a channel's word means.
enum class channel_kind : std::uint8_t {
    unused,   ///< no output of the rig: kept fully off
    pulse_us, ///< the word is a pulse in µs (0: fully off)
    duty,     ///< the word is the OFF count, 0 … 4095 (0: fully off, 4095 and up: fully on)
};

using channel_bytes = std::array<std::uint8_t, 4>; ///< ON_L, ON_H, OFF_L, OFF_H

inline constexpr channel_bytes full_off{0x00, 0x00, 0x00, 0x10};
inline constexpr channel_bytes full_on{0x00, 0x10, 0x00, 0x00};

[[nodiscard]] constexpr channel_bytes off_at(long count) noexcept {
    return {0x00, 0x00, static_cast<std::uint8_t>(count & 0xff), static_cast<std::uint8_t>((count >> 8) & 0x0f)};
}

/// The LEDn bytes for `word` on a channel of `kind`, the chip at `oscillator_hz` and `prescale`.
[[nodiscard]] inline channel_bytes encode(channel_kind kind, std::uint16_t word, double oscillator_hz,
                                          std::uint8_t prescale) noexcept {
    if (kind == channel_kind::unused || word == 0) {
        return full_off;
    }
    long count = word;
    if (kind == channel_kind::pulse_us) {
        count = pulse_counts(word, oscillator_hz, prescale);
        if (count <= 0) {
            return full_off;
        }
    }
    // A duty of 4095 counts and up is fully on (an OFF at 4095 would still leave one count low).
    const long full = kind == channel_kind::duty ? counts_per_period - 1 : counts_per_period;
    return count >= full ? full_on : off_at(count);
}

} // namespace kr::hal::pca9685
