// The PCA9685's PWM timing, as its data sheet (NXP, rev. 4, §7.3.5) gives it: the internal
// oscillator (nominally 25 MHz) divided by 4096 × (PRE_SCALE + 1) is the PWM frequency, and a
// period is 4096 counts. Pure arithmetic, shared by the rig's checks and the I2C backend.
//
// The oscillator is the part's weak point: the internal one is specified 25 MHz ± a few per cent
// and real boards run anywhere from about 23 to 27 MHz, so a 1500 µs pulse asked for at 25 MHz
// can leave the chip as 1400 or 1600 µs. A rig corrects it with the oscillator it measured:
// oscillator_hz = the PWM frequency measured on an output × 4096 × (PRE_SCALE + 1).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>

namespace kr::hal::pca9685 {

inline constexpr int counts_per_period = 4096;
inline constexpr double min_pwm_hz = 24;   ///< PRE_SCALE 255 at 25 MHz
inline constexpr double max_pwm_hz = 1526; ///< PRE_SCALE 3 at 25 MHz (the chip's floor)
inline constexpr int min_prescale = 3;
inline constexpr int max_prescale = 255;

/// PRE_SCALE for `pwm_hz`: round(osc / (4096 × pwm_hz)) − 1, the data sheet's formula; none when
/// it falls outside 3 … 255.
[[nodiscard]] inline std::optional<std::uint8_t> prescale_for(double oscillator_hz, double pwm_hz) noexcept {
    if (!(oscillator_hz > 0) || !(pwm_hz > 0)) {
        return std::nullopt;
    }
    const double p = std::round(oscillator_hz / (counts_per_period * pwm_hz)) - 1;
    if (p < min_prescale || p > max_prescale) {
        return std::nullopt;
    }
    return static_cast<std::uint8_t>(p);
}

/// The frequency the chip actually runs at with `prescale`.
[[nodiscard]] inline double actual_pwm_hz(double oscillator_hz, std::uint8_t prescale) noexcept {
    return oscillator_hz / (counts_per_period * (prescale + 1.0));
}

/// The period at `prescale`, µs.
[[nodiscard]] inline double period_us(double oscillator_hz, std::uint8_t prescale) noexcept {
    return 1e6 / actual_pwm_hz(oscillator_hz, prescale);
}

/// A pulse of `us` µs in counts of the period (rounded to nearest), not clamped.
[[nodiscard]] inline long pulse_counts(double us, double oscillator_hz, std::uint8_t prescale) noexcept {
    return std::lround(us * oscillator_hz / ((prescale + 1.0) * 1e6));
}

} // namespace kr::hal::pca9685
