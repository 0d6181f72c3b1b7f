#include "kr/firmware/player/output_mapping.hpp"

#include <algorithm>
#include <cmath>

#include "kr/core/motion/pan_tilt.hpp"

namespace kr::player {

mapped_register map_register(const rig::register_target& t, double v) noexcept {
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

mapped_register off_words(const rig::register_target& t) noexcept {
    mapped_register out;
    out.device_value = t.off_word;
    out.words = hal::modbus::encode(t.off_word, t.format, t.order);
    return out;
}

double led_level(const rig::output_model& o, double component) noexcept {
    const double c = std::clamp(component, 0.0, 1.0);
    return o.gamma == 1.0 ? c : std::pow(c, o.gamma);
}

mapped_register map_rgb_component(const rig::output_model& o, std::size_t c, double component) noexcept {
    return map_register(o.rgb[c], led_level(o, component));
}

std::array<mapped_register, 3> map_rgb(const rig::output_model& o, const std::array<double, 3>& rgb) noexcept {
    return {map_rgb_component(o, 0, rgb[0]), map_rgb_component(o, 1, rgb[1]), map_rgb_component(o, 2, rgb[2])};
}

pan_tilt_degrees pan_tilt_targets(const rig::output_model& o, core::quat<double> q, double reference_pan_deg) noexcept {
    const auto a = core::pan_tilt_from(q, axis_index(o.pan_axis), axis_index(o.tilt_axis));
    return {core::continuous_angle(reference_pan_deg / degrees_per_radian, a.pan) * degrees_per_radian,
            a.tilt * degrees_per_radian};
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

} // namespace kr::player
