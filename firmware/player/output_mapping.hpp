// The one mapper: from a channel's value (after the safety envelope) to what its output sends,
// as the rig describes it (docs/rig-format.md), over the player's rig tables (rig_tables.hpp).
// The player calls these every tick — on a PC in double, on a microcontroller in Q16.16 — and
// nothing else maps an output; they do not allocate.
//
// Register targets, in this order: trim (centre adjustment) → limits (channel units, the safe
// range of what is sent) → reverse (mirror within the map's `in` range) → map (linear to device units) →
// encode (round to nearest, ties away from zero, saturate to the format). RGB components are
// clamped to [0, 1] and raised to `gamma` first (LED brightness is not linear in duty; in fixed
// point through a table, linear between its 257 entries). Digital outputs switch with
// hysteresis and honour minimum on/off times. Pan-tilt outputs decompose the orientation
// (core/motion/pan_tilt.hpp) into pan and tilt in degrees, the pan continuous relative to a
// reference (where the pan axis is), then map each axis like a register target.
//
// Instantiated for double and Q16.16 (output_mapping.cpp).
#pragma once

#include <cstddef>
#include <numbers>

#include "kr/core/geometry/quat.hpp"
#include "kr/core/number/numeric.hpp"
#include "kr/core/time.hpp"
#include "kr/firmware/player/rig_tables.hpp"

namespace kr::player {

inline constexpr double degrees_per_radian = 180.0 / std::numbers::pi;

template <typename T>
struct mapped_register {
    device_number<T> device_value{};  ///< after the map, before rounding
    hal::modbus::encoded_words words; ///< what goes on the wire
    bool limited = false;             ///< the limits clamped the value
};

/// A device value as a double, for reports.
template <typename T>
[[nodiscard]] constexpr double device_value_to_double(device_number<T> v) noexcept {
    if constexpr (core::is_fixed_v<T>) {
        return static_cast<double>(v) / static_cast<double>(std::int64_t{1} << T::frac_bits);
    } else {
        return v;
    }
}

/// A register target's words for `channel_value` (channel units).
template <typename T>
[[nodiscard]] mapped_register<T> map_register(const axis_entry<T>& axis, T channel_value) noexcept;

/// The words of the target's e-stop `off` value (a device value, e.g. 0 µs: no servo pulse).
template <typename T>
[[nodiscard]] mapped_register<T> off_words(const axis_entry<T>& axis) noexcept;

/// An RGB component as the LED gets it: clamped to [0, 1], then raised to the output's gamma.
template <typename T>
[[nodiscard]] T led_level(const output_entry<T>& output, T component) noexcept;

/// One RGB component (its axis entry): led_level, then that component's register map.
template <typename T>
[[nodiscard]] mapped_register<T> map_rgb_component(const output_entry<T>& output, const axis_entry<T>& component_axis,
                                                   T component) noexcept;

/// 0, 1, 2 for a rig's axis letter 'X', 'Y', 'Z'.
[[nodiscard]] constexpr int axis_index(char axis) noexcept { return axis == 'X' ? 0 : (axis == 'Y' ? 1 : 2); }

/// A pan-tilt output's targets in degrees, before limits: the orientation decomposed on the rig's
/// axes, the pan taken continuous relative to `reference_pan_deg` (so the head never swings the
/// long way round through ±180°).
template <typename T>
struct pan_tilt_degrees {
    T pan{};
    T tilt{};
};
template <typename T>
[[nodiscard]] pan_tilt_degrees<T> pan_tilt_targets(const output_entry<T>& output, core::quat<core::unit_t<T>> orientation,
                                                   T reference_pan_deg) noexcept;

/// A line or coil: hysteresis and minimum on/off times need the previous state.
template <typename T>
class digital_output_state {
public:
    digital_output_state() noexcept = default;
    explicit digital_output_state(const output_entry<T>& output) noexcept
        : m_threshold(output.threshold), m_half_band(output.half_band), m_min_on(output.min_on),
          m_min_off(output.min_off) {}

    /// The level for `value` at time `now`; starts off.
    bool update(T value, core::micros now) noexcept;
    /// The level when `wanted` is asked at `now` (a safe level: no threshold, the same minimum times).
    bool update_level(bool wanted, core::micros now) noexcept;
    [[nodiscard]] bool level() const noexcept { return m_level; }

private:
    T m_threshold{};
    T m_half_band{};
    core::micros m_min_on = 0;
    core::micros m_min_off = 0;
    bool m_level = false;
    bool m_changed_once = false;
    core::micros m_last_change = 0;
};

} // namespace kr::player
