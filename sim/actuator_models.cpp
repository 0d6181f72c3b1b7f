#include "kr/sim/actuator_models.hpp"

#include <algorithm>
#include <cmath>

namespace kr::sim {

rig::actuator_kind resolve_actuator(const rig::output_model& output, const rig::register_target& target) noexcept {
    const rig::actuator_kind k = output.kind == rig::output_kind::line || output.kind == rig::output_kind::coil
                                     ? output.valve.kind
                                     : target.actuator.kind;
    if (k != rig::actuator_kind::automatic) {
        return k;
    }
    switch (output.kind) {
    case rig::output_kind::line:
    case rig::output_kind::coil: return rig::actuator_kind::valve;
    case rig::output_kind::rgb: return rig::actuator_kind::none;
    case rig::output_kind::reg:
    case rig::output_kind::pan_tilt: {
        const double lo = std::min(target.map.out0, target.map.out1), hi = std::max(target.map.out0, target.map.out1);
        return lo >= 400 && hi <= 2600 && hi > lo ? rig::actuator_kind::servo : rig::actuator_kind::none;
    }
    }
    return rig::actuator_kind::none;
}

servo_model::servo_model(const rig::register_target& target, const rig::actuator_model& params) noexcept
    : m_target(target), m_speed(60.0 / params.seconds_per_60deg), m_resolution(params.resolution_us) {
    const double units_per_us = std::abs((target.map.in1 - target.map.in0) / (target.map.out1 - target.map.out0));
    m_deadband = params.deadband_us * units_per_us;
}

double servo_model::channel_value(double pulse) const noexcept {
    const rig::linear_map& m = m_target.map;
    double v = m.in0 + (pulse - m.out0) * (m.in1 - m.in0) / (m.out1 - m.out0);
    if (m_target.reverse) {
        v = m.in0 + m.in1 - v;
    }
    return v - m_target.trim;
}

double servo_model::step(double pulse, double dt) noexcept {
    if (m_resolution > 0) {
        pulse = std::round(pulse / m_resolution) * m_resolution; // what the servo's electronics resolve
    }
    const double wanted = channel_value(pulse);
    const double error = wanted - m_position;
    if (std::abs(error) <= m_deadband / 2) {
        return m_position; // inside the deadband the servo does not react
    }
    const double reach = m_speed * dt;
    m_position += std::clamp(error, -reach, reach);
    return m_position;
}

bool valve_model::step(bool commanded, double dt) noexcept {
    if (commanded != m_commanded) {
        m_commanded = commanded;
        m_held = 0;
    }
    m_held += dt;
    // The valve follows a command only once it has lasted its minimum time.
    if (m_commanded != m_open && m_held + 1e-9 >= (m_commanded ? m_min_on : m_min_off)) {
        m_open = m_commanded;
    }
    return m_open;
}

} // namespace kr::sim
