// What the hardware behind an output does with what it is sent, for keyrig sim: a hobby servo
// (limited speed, a deadband, pulse widths quantized to its resolution) and a valve (a pulse or
// gap shorter than its minimum does not actuate it). The report compares the modelled actuator
// with what the envelope asked, to show where a real servo could not keep up.
#pragma once

#include "kr/formats/rig/rig_model.hpp"

namespace kr::sim {

/// The actuator kind an output gets when its rig says "automatic": a servo for a register (or a
/// pan/tilt axis) whose map's output range reads like a pulse width (400…2600 µs), else none.
[[nodiscard]] rig::actuator_kind resolve_actuator(const rig::output_model& output,
                                                  const rig::register_target& target) noexcept;

class servo_model {
public:
    servo_model(const rig::register_target& target, const rig::actuator_model& params) noexcept;

    /// Starts at rest at `position` (channel units).
    void reset(double position) noexcept { m_position = position; }
    /// One tick of `dt` s with `pulse` (device units, µs) commanded; returns the servo's position.
    double step(double pulse, double dt) noexcept;
    [[nodiscard]] double position() const noexcept { return m_position; }
    /// The channel value a pulse width stands for (the inverse of the output's map).
    [[nodiscard]] double channel_value(double pulse) const noexcept;

private:
    const rig::register_target& m_target;
    double m_speed;    // channel units per second
    double m_deadband; // channel units
    double m_resolution;
    double m_position = 0;
};

class valve_model {
public:
    explicit valve_model(const rig::actuator_model& params) noexcept
        : m_min_on(params.min_on_ms / 1000), m_min_off(params.min_off_ms / 1000) {}

    /// One tick: the line is `commanded`; returns whether the valve is open.
    bool step(bool commanded, double dt) noexcept;
    [[nodiscard]] bool open() const noexcept { return m_open; }

private:
    double m_min_on, m_min_off;
    bool m_open = false;
    bool m_commanded = false;
    double m_held = 0; // how long the command has been what it is
};

} // namespace kr::sim
