// From a channel's value to what its output sends, as the rig describes it (docs/rig-format.md).
// The player calls these every tick; they do not allocate.
//
// Register targets, in this order: limits (channel units, the show's safe range) → trim (centre
// adjustment) → reverse (mirror within the map's `in` range) → map (linear to device units) →
// encode (round to nearest, saturate to the format). RGB components are clamped to [0, 1] and
// raised to `gamma` first. Digital outputs switch with hysteresis and honour minimum on/off
// times. Pan-tilt outputs decompose the orientation (core/motion/pan_tilt.hpp), keep the pan
// continuous across ±180°, then map each axis like a register target (in degrees).
#pragma once

#include <array>

#include "kr/core/geometry/quat.hpp"
#include "kr/core/time.hpp"
#include "kr/formats/rig/rig_model.hpp"

namespace kr::rig {

struct mapped_register {
    double device_value = 0;          ///< after the map, before rounding
    hal::modbus::encoded_words words; ///< what goes on the wire
    bool limited = false;             ///< the limits clamped the value
};

[[nodiscard]] mapped_register map_register(const register_target& target, double channel_value) noexcept;

[[nodiscard]] std::array<mapped_register, 3> map_rgb(const output_model& output, const std::array<double, 3>& rgb) noexcept;

/// A line or coil: hysteresis and minimum on/off times need the previous state.
class digital_output_state {
public:
    explicit digital_output_state(const output_model& output) noexcept
        : m_threshold(output.threshold), m_half_band(output.hysteresis / 2),
          m_min_on(static_cast<core::micros>(output.min_on_ms * 1000)),
          m_min_off(static_cast<core::micros>(output.min_off_ms * 1000)) {}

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

/// A pan-tilt head: keeps the previous pan so that it stays continuous.
class pan_tilt_state {
public:
    explicit pan_tilt_state(const output_model& output) noexcept : m_output(output) {}

    struct result {
        double pan_deg = 0;  ///< after continuity, before limits
        double tilt_deg = 0;
        mapped_register pan;
        mapped_register tilt;
    };
    [[nodiscard]] result update(core::quat<double> orientation) noexcept;

private:
    const output_model& m_output;
    bool m_started = false;
    double m_previous_pan = 0; // radians
};

} // namespace kr::rig
