#include "kr/firmware/player/output_mapping.hpp"

#include <cmath>

#include "kr/core/motion/pan_tilt.hpp"
#include "kr/core/number/wide_int.hpp"

namespace kr::player {
namespace {

template <typename T>
T clamp_to(T v, T lo, T hi) noexcept {
    return v < lo ? lo : (hi < v ? hi : v);
}

/// The device value of channel value v (after limits and trim): reverse, then the linear map.
template <typename T>
device_number<T> apply_map(const device_map<T>& m, T v, bool reverse) noexcept {
    if constexpr (core::is_fixed_v<T>) {
        // In 64 bits: in0 + in1 − v may leave Q16.16 even when each of them is inside it.
        const std::int64_t from_in0 = reverse ? static_cast<std::int64_t>(m.in1.raw()) - v.raw()
                                              : static_cast<std::int64_t>(v.raw()) - m.in0.raw();
        return m.out0 + core::detail::mul_q32_round(from_in0, m.slope_q32);
    } else {
        if (reverse) {
            v = m.in0 + m.in1 - v;
        }
        return m.out0 + (v - m.in0) * (m.out1 - m.out0) / (m.in1 - m.in0);
    }
}

/// The register words of a device value: rounded to nearest (ties away from zero), saturated.
template <typename T>
hal::modbus::encoded_words encode_device(device_number<T> v, hal::modbus::register_format format,
                                         hal::modbus::word_order order) noexcept {
    if constexpr (core::is_fixed_v<T>) {
        if (format == hal::modbus::register_format::f32) {
            // Exact scaling by a power of two after one rounding to float.
            return hal::modbus::encode_float(static_cast<float>(v) * (1.0f / static_cast<float>(1 << T::frac_bits)),
                                             order, false);
        }
        constexpr std::int64_t half = std::int64_t{1} << (T::frac_bits - 1);
        const std::int64_t rounded = v >= 0 ? (v + half) >> T::frac_bits : -((half - v) >> T::frac_bits);
        return hal::modbus::encode_integer(rounded, format, order);
    } else {
        return hal::modbus::encode(v, format, order);
    }
}

/// A unit-type angle (Q3.29 radians in fixed point) as a value (Q16.16).
template <typename T>
T as_value(core::unit_t<T> u) noexcept {
    if constexpr (core::is_fixed_v<T>) {
        return T::convert(u);
    } else {
        return u;
    }
}

} // namespace

// Built whole, not default-built and then filled: that is a memset call on the M0, every
// output every tick.
template <typename T>
mapped_register<T> map_register(const axis_entry<T>& a, T v) noexcept {
    v = v + a.trim;
    bool limited = false;
    if (a.has_limits) {
        const T clamped = clamp_to(v, a.trimmed_min, a.trimmed_max);
        limited = clamped != v;
        v = clamped;
    }
    const device_number<T> device_value = apply_map(a.map, v, a.reverse);
    return {device_value, encode_device<T>(device_value, a.format, a.order), limited};
}

template <typename T>
mapped_register<T> off_words(const axis_entry<T>& a) noexcept {
    return {a.off_value, encode_device<T>(a.off_value, a.format, a.order), false};
}

template <typename T>
T led_level(const output_entry<T>& o, T component) noexcept {
    const T c = clamp_to(component, T(0), T(1));
    if constexpr (core::is_fixed_v<T>) {
        if (o.gamma_table == nullptr) {
            return c;
        }
        // gamma_segments = 256 segments over [0, 1]: the top 8 of the 16 fraction bits pick the
        // segment, the low 8 interpolate within it.
        constexpr int shift = T::frac_bits - 8;
        static_assert(gamma_segments == 256 && shift >= 0);
        const std::int32_t i = c.raw() >> shift;
        if (i >= gamma_segments) {
            return T::from_raw(o.gamma_table[gamma_segments]);
        }
        const std::int64_t within = c.raw() & ((1 << shift) - 1);
        const std::int64_t lo = o.gamma_table[i], hi = o.gamma_table[i + 1];
        return T::from_raw(static_cast<std::int32_t>(lo + core::detail::shift_round((hi - lo) * within, shift)));
    } else {
        return o.gamma == 1.0 ? c : std::pow(c, static_cast<T>(o.gamma));
    }
}

template <typename T>
mapped_register<T> map_rgb_component(const output_entry<T>& o, const axis_entry<T>& component_axis,
                                     T component) noexcept {
    return map_register(component_axis, led_level(o, component));
}

template <typename T>
pan_tilt_degrees<T> pan_tilt_targets(const output_entry<T>& o, core::quat<core::unit_t<T>> q,
                                     T reference_pan_deg) noexcept {
    const auto a = core::pan_tilt_from(q, o.pan_axis, o.tilt_axis);
    const T per_radian = core::from_double<T>(degrees_per_radian);
    // Continued in degrees, where the reference is: no division by the degrees a radian.
    return {core::continuous_angle(reference_pan_deg, as_value<T>(a.pan) * per_radian, T(180)),
            as_value<T>(a.tilt) * per_radian};
}

template <typename T>
bool digital_output_state<T>::update(T value, core::micros now) noexcept {
    bool wanted = m_level;
    if (value >= m_threshold + m_half_band) {
        wanted = true;
    } else if (value < m_threshold - m_half_band) {
        wanted = false;
    }
    return update_level(wanted, now);
}

template <typename T>
bool digital_output_state<T>::update_level(bool wanted, core::micros now) noexcept {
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

#define KR_INSTANTIATE_OUTPUT_MAPPING(T)                                                                               \
    template mapped_register<T> map_register<T>(const axis_entry<T>&, T) noexcept;                                     \
    template mapped_register<T> off_words<T>(const axis_entry<T>&) noexcept;                                           \
    template T led_level<T>(const output_entry<T>&, T) noexcept;                                                       \
    template mapped_register<T> map_rgb_component<T>(const output_entry<T>&, const axis_entry<T>&, T) noexcept;        \
    template pan_tilt_degrees<T> pan_tilt_targets<T>(const output_entry<T>&, core::quat<core::unit_t<T>>, T) noexcept; \
    template class digital_output_state<T>;

#if !defined(KR_FIXED_POINT_ONLY)
KR_INSTANTIATE_OUTPUT_MAPPING(double)
#endif
KR_INSTANTIATE_OUTPUT_MAPPING(core::q16_16)

} // namespace kr::player
