#include "kr/firmware/player/output_mapping.hpp"

#include <algorithm>
#include <cmath>

#include "kr/core/motion/pan_tilt.hpp"

namespace kr::rig {
namespace {

int axis_index(char axis) { return axis == 'X' ? 0 : (axis == 'Y' ? 1 : 2); }

constexpr double rad_to_deg = 180.0 / 3.14159265358979323846;

} // namespace

mapped_register map_register(const register_target& t, double v) noexcept {
    mapped_register out;
    if (t.limits.present) {
        const double clamped = std::clamp(v, t.limits.min, t.limits.max);
        out.limited = clamped != v;
        v = clamped;
    }
    v += t.trim;
    if (t.reverse) {
        v = t.map.in0 + t.map.in1 - v;
    }
    out.device_value = t.map.apply(v);
    out.words = hal::modbus::encode(out.device_value, t.format, t.order);
    return out;
}

std::array<mapped_register, 3> map_rgb(const output_model& o, const std::array<double, 3>& rgb) noexcept {
    std::array<mapped_register, 3> out;
    for (std::size_t c = 0; c < 3; ++c) {
        const double component = std::clamp(rgb[c], 0.0, 1.0);
        out[c] = map_register(o.rgb[c], o.gamma == 1.0 ? component : std::pow(component, o.gamma));
    }
    return out;
}

bool digital_output_state::update(double value, core::micros now) noexcept {
    bool wanted = m_level;
    if (value >= m_threshold + m_half_band) {
        wanted = true;
    } else if (value < m_threshold - m_half_band) {
        wanted = false;
    }
    if (wanted != m_level) {
        const core::micros held = now - m_last_change;
        const core::micros minimum = m_level ? m_min_on : m_min_off;
        if (!m_changed_once || held >= minimum) {
            m_level = wanted;
            m_last_change = now;
            m_changed_once = true;
        }
    }
    return m_level;
}

pan_tilt_state::result pan_tilt_state::update(core::quat<double> q) noexcept {
    const auto a = core::pan_tilt_from(q, axis_index(m_output.pan_axis), axis_index(m_output.tilt_axis));
    const double pan = m_started ? core::continuous_angle(m_previous_pan, a.pan) : a.pan;
    m_previous_pan = pan;
    m_started = true;
    result r;
    r.pan_deg = pan * rad_to_deg;
    r.tilt_deg = a.tilt * rad_to_deg;
    r.pan = map_register(m_output.pan, r.pan_deg);
    r.tilt = map_register(m_output.tilt, r.tilt_deg);
    return r;
}

} // namespace kr::rig
