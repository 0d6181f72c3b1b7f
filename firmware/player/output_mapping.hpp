// The one mapper: from a channel's value (after the safety envelope) to what its output sends,
// as the rig describes it (docs/rig-format.md). The player calls these every tick and nothing
// else maps an output; they do not allocate.
//
// Register targets, in this order: limits (channel units, the show's safe range) → trim (centre
// adjustment) → reverse (mirror within the map's `in` range) → map (linear to device units) →
// encode (round to nearest, saturate to the format). RGB components are clamped to [0, 1] and
// raised to `gamma` first (LED brightness is not linear in duty). Digital outputs switch with
// hysteresis and honour minimum on/off times. Pan-tilt outputs decompose the orientation
// (core/motion/pan_tilt.hpp) into pan and tilt in degrees, the pan continuous relative to a
// reference (where the pan axis is), then map each axis like a register target.
#pragma once

#include <array>
#include <cstddef>
#include <numbers>

#include "kr/core/geometry/quat.hpp"
#include "kr/core/time.hpp"
#include "kr/formats/rig/rig_model.hpp"

namespace kr::player {

inline constexpr double degrees_per_radian = 180.0 / std::numbers::pi;

struct mapped_register {
    double device_value = 0;          ///< after the map, before rounding
    hal::modbus::encoded_words words; ///< what goes on the wire
    bool limited = false;             ///< the limits clamped the value
};

/// A register target's words for `channel_value` (channel units).
[[nodiscard]] mapped_register map_register(const rig::register_target& target, double channel_value) noexcept;

/// The words of the target's e-stop `off` value (a device value, e.g. 0 µs: no servo pulse).
[[nodiscard]] mapped_register off_words(const rig::register_target& target) noexcept;

/// An RGB component as the LED gets it: clamped to [0, 1], then raised to the output's gamma.
[[nodiscard]] double led_level(const rig::output_model& output, double component) noexcept;

/// RGB component `c` (0, 1, 2) of an rgb output: led_level, then that component's register map.
[[nodiscard]] mapped_register map_rgb_component(const rig::output_model& output, std::size_t c,
                                                double component) noexcept;
[[nodiscard]] std::array<mapped_register, 3> map_rgb(const rig::output_model& output,
                                                     const std::array<double, 3>& rgb) noexcept;

/// 0, 1, 2 for a rig's axis letter 'X', 'Y', 'Z'.
[[nodiscard]] constexpr int axis_index(char axis) noexcept { return axis == 'X' ? 0 : (axis == 'Y' ? 1 : 2); }

/// A pan-tilt output's targets in degrees, before limits: the orientation decomposed on the rig's
/// axes, the pan taken continuous relative to `reference_pan_deg` (so the head never swings the
/// long way round through ±180°).
struct pan_tilt_degrees {
    double pan = 0;
    double tilt = 0;
};
[[nodiscard]] pan_tilt_degrees pan_tilt_targets(const rig::output_model& output, core::quat<double> orientation,
                                                double reference_pan_deg) noexcept;

/// A line or coil: hysteresis and minimum on/off times need the previous state.
class digital_output_state {
public:
    explicit digital_output_state(const rig::output_model& output) noexcept
        : m_threshold(output.threshold), m_half_band(output.hysteresis / 2),
          m_min_on(core::micros_from_seconds(output.min_on_ms * 1e-3)),
          m_min_off(core::micros_from_seconds(output.min_off_ms * 1e-3)) {}

    /// The level for `value` at time `now`; starts off.
    bool update(double value, core::micros now) noexcept;
    [[nodiscard]] bool level() const noexcept { return m_level; }

private:
    double m_threshold;
    double m_half_band;
    core::micros m_min_on;
    core::micros m_min_off;
    bool m_level = false;
    bool m_changed_once = false;
    core::micros m_last_change = 0;
};

} // namespace kr::player
