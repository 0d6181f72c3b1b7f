#include "kr/core/curves/easing.hpp"

#include <type_traits>

#include "kr/core/number/fixed_math.hpp"

namespace kr::core {
namespace {

template <typename V>
V widen(unit_t<V> u) {
    if constexpr (is_fixed_v<V>) {
        return V::convert(u);
    } else {
        return u;
    }
}
template <typename V>
unit_t<V> narrow(V v) {
    if constexpr (is_fixed_v<V>) {
        return unit_t<V>::convert(v);
    } else {
        return v;
    }
}

// u·k in the value format, rounded once (k up to ~100: beyond the unit format's range).
template <typename V>
V times_int(unit_t<V> u, int k) {
    if constexpr (is_fixed_v<V>) {
        constexpr int shift = unit_t<V>::frac_bits - V::frac_bits;
        return V::from_raw(detail::saturate32(detail::shift_round(static_cast<std::int64_t>(u.raw()) * k, shift)));
    } else {
        return u * static_cast<V>(k);
    }
}

// a / b for a value a and a unit b, in the value format, rounded once.
template <typename V>
V value_over_unit(V a, unit_t<V> b) {
    if constexpr (is_fixed_v<V>) {
        return V::from_raw(detail::muldiv_round(a.raw(), unit_t<V>::one_raw, b.raw()));
    } else {
        return a / b;
    }
}

// 2^x and sin x of a value-format argument, at unit-format precision.
template <typename V>
unit_t<V> exp2_unit(V x) {
    if constexpr (is_fixed_v<V>) {
        return exp2_as<unit_t<V>::frac_bits>(x);
    } else {
        return exp2(x);
    }
}
template <typename V>
unit_t<V> sin_unit(V x) {
    if constexpr (is_fixed_v<V>) {
        return sin_as<unit_t<V>::frac_bits>(x);
    } else {
        return sin(x);
    }
}

template <typename V>
unit_t<V> bounce_out(unit_t<V> s) {
    using U = unit_t<V>;
    // Penner's 7.5625·(s − c)² + k, with 7.5625 = 2.75² (beyond Q3.29's range) written as
    // (2.75·(s − c))² + k; on each piece |2.75·(s − c)| ≤ 1.
    auto piece = [&](U offset, U add) {
        const U x = (s - offset) * from_double<U>(2.75);
        return x * x + add;
    };
    if (s < from_double<U>(1 / 2.75)) {
        return piece(U(0), U(0));
    }
    if (s < from_double<U>(2 / 2.75)) {
        return piece(from_double<U>(1.5 / 2.75), from_double<U>(0.75));
    }
    if (s < from_double<U>(2.5 / 2.75)) {
        return piece(from_double<U>(2.25 / 2.75), from_double<U>(0.9375));
    }
    return piece(from_double<U>(2.625 / 2.75), from_double<U>(0.984375));
}

// The "in" curve at x, given also x − 1 (accurate even where x ≈ 1).
template <typename V>
unit_t<V> ease_in(const ease_spec<unit_t<V>>& spec, unit_t<V> x, unit_t<V> x_minus_1, bool in_out) {
    using U = unit_t<V>;
    const U one(1);
    switch (spec.type) {
    case ease_type::sine: return one - cos(x * from_double<U>(1.5707963267948966));
    case ease_type::quad: return x * x;
    case ease_type::cubic: return x * x * x;
    case ease_type::quart: return (x * x) * (x * x);
    case ease_type::quint: return (x * x) * (x * x) * x;
    case ease_type::expo: {
        if (x <= U(0)) {
            return U(0);
        }
        // 2^(10(x − 1)), lowered by its value 2^−10 at x = 0 and stretched back to reach 1:
        // continuous at both ends (Penner's original jumps by 2^−10 there), as Blender has it.
        const U floor = from_double<U>(1.0 / 1024);
        return (exp2_unit<V>(times_int<V>(x_minus_1, 10)) - floor) * from_double<U>(1024.0 / 1023);
    }
    case ease_type::circ: return one - sqrt(x_minus_1 * -(x + one)); // 1 − √((1 − x)(1 + x))
    case ease_type::back: {
        // x²((c + 1)x − c) = x³ + c·x²(x − 1); c (up to 4.6 for in_out) is a value, not a unit.
        V c = widen<V>(spec.back);
        if (in_out) {
            c = c * from_double<V>(1.525);
        }
        return x * x * x + narrow<V>(scale(c, x * x * x_minus_1));
    }
    case ease_type::bounce: return one - bounce_out<V>(-x_minus_1);
    case ease_type::elastic: {
        if (x <= U(0)) {
            return U(0);
        }
        if (!(x_minus_1 < U(0))) {
            return one;
        }
        U a = spec.amplitude;
        const U p = spec.period;
        // 2π/p and the angle reach beyond Q3.29's ±4 for short periods: both are values.
        const V two_pi_over_p = value_over_unit<V>(from_double<V>(6.283185307179586), p);
        U shift;
        if (a <= one) {
            a = one;
            shift = p * from_double<U>(0.25);
        } else {
            shift = p * from_double<U>(1 / 6.283185307179586) * asin(one / a);
        }
        const U decay = exp2_unit<V>(times_int<V>(x_minus_1, 10));
        const V angle = scale(two_pi_over_p, x_minus_1 - shift);
        return -(a * decay * sin_unit<V>(angle));
    }
    }
    return x;
}

// Blender's elastic (BLI_easing_elastic_ease_*), normalised by the change: x is the phase
// (τ in Blender: s − 1 for in, −s for out, 2s − 1 for in_out), a the amplitude relative to the
// change, p the period relative to the segment, σ the sign of the change.
template <typename V>
unit_t<V> blender_elastic(const ease_spec<unit_t<V>>& spec, unit_t<V> s, unit_t<V> r, bool falling) {
    using U = unit_t<V>;
    const U one(1), zero(0);
    const U a = spec.amplitude, p = spec.period;
    U x = -r; // the phase τ ∈ (−1, 0) (in, out) or (−1, 1) (in_out)
    if (spec.mode == ease_mode::out) {
        x = -s;
    } else if (spec.mode == ease_mode::in_out) {
        x = s - r; // 2s − 1
    }
    U f = one;   // Blender's f: the swing's scale
    U shift;     // Blender's s, relative
    U amp = one; // the amplitude over the change (signed)
    if (a < one) {
        shift = p * from_double<U>(0.25);
        // elastic_blend: the amplitude's share of the change, blended to 1 at the key.
        f = a;
        const U ax = abs(x);
        if (ax < shift) {
            const U l = ax / shift; // < 1: ax < shift
            f = f * l + (one - l);
        }
    } else {
        shift = p * from_double<U>(1 / 6.283185307179586) * asin(one / a);
        amp = a;
        if (falling) {
            shift = -shift;
            amp = -a;
        }
    }
    const V two_pi_over_p = value_over_unit<V>(from_double<V>(6.283185307179586), p);
    auto swing = [&](U phase) { // amp·2^(10τ)·sin((τ − s)·2π/p)
        return amp * exp2_unit<V>(times_int<V>(phase, 10)) * sin_unit<V>(scale(two_pi_over_p, phase - shift));
    };
    switch (spec.mode) {
    case ease_mode::in: return -(f * swing(x));
    case ease_mode::out: return one + f * swing(x);
    case ease_mode::in_out:
        if (x < zero) {
            return -(f * from_double<U>(0.5)) * swing(x);
        }
        return one + f * from_double<U>(0.5) * swing(-x);
    }
    return s;
}

template <typename V>
unit_t<V> progress(const ease_spec<unit_t<V>>& spec, micros elapsed, micros span, bool falling) {
    using U = unit_t<V>;
    if (elapsed <= 0) {
        return U(0);
    }
    if (elapsed >= span) {
        return U(1);
    }
    const U one(1);
    const U s = unit_ratio<U>(elapsed, span);
    const U r = unit_ratio<U>(span - elapsed, span); // 1 − s, formed directly
    if (spec.type == ease_type::elastic && spec.style == elastic_style::blender) {
        return blender_elastic<V>(spec, s, r, falling);
    }
    switch (spec.mode) {
    case ease_mode::in: return ease_in<V>(spec, s, -r, false);
    case ease_mode::out: return one - ease_in<V>(spec, r, -s, false);
    case ease_mode::in_out: {
        const U half = from_double<U>(0.5);
        if (2 * elapsed < span) {
            return ease_in<V>(spec, s + s, s - r, true) * half;
        }
        return one - ease_in<V>(spec, r + r, r - s, true) * half;
    }
    }
    return s;
}

} // namespace

template <typename V>
unit_t<V> ease_progress(const ease_spec<unit_t<V>>& spec, micros elapsed, micros span, bool falling) noexcept {
    if constexpr (std::is_same_v<V, float>) {
        const ease_spec<double> wide{spec.type, spec.mode, spec.back, spec.amplitude, spec.period, spec.style};
        return static_cast<float>(progress<double>(wide, elapsed, span, falling));
    } else {
        return progress<V>(spec, elapsed, span, falling);
    }
}

template float ease_progress<float>(const ease_spec<float>&, micros, micros, bool) noexcept;
template double ease_progress<double>(const ease_spec<double>&, micros, micros, bool) noexcept;
template q3_29 ease_progress<q16_16>(const ease_spec<q3_29>&, micros, micros, bool) noexcept;

} // namespace kr::core
