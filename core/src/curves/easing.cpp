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

// 2^−k in U (1 when k = 0): the scaled progress's "1".
template <typename U>
U one_over_2_to(int k) {
    if constexpr (is_fixed_v<U>) {
        return U::from_raw(U::one_raw >> k);
    } else {
        return U(1) / static_cast<U>(std::int64_t{1} << k);
    }
}

// u ÷ 2^k, rounded once (u itself when k = 0).
template <typename U>
U shrink(U u, int k) {
    if constexpr (is_fixed_v<U>) {
        return k == 0 ? u : U::from_raw(static_cast<std::int32_t>(detail::shift_round(u.raw(), k)));
    } else {
        return u / static_cast<U>(std::int64_t{1} << k);
    }
}

// u · 2^k for a u whose product stays in range.
template <typename U>
U grow(U u, int k) {
    if constexpr (is_fixed_v<U>) {
        return U::from_raw(static_cast<std::int32_t>(static_cast<std::uint32_t>(u.raw()) << k));
    } else {
        return u * static_cast<U>(std::int64_t{1} << k);
    }
}

// The elastic's angular rate ω = 2π/period (period relative, signed) in the value format: the
// angle at phase τ is ω·τ − φ, where φ = ω·shift is π/2 or asin(1/a) whatever the period's
// size and sign, so no shift of the period's size is ever formed (a long period's would leave
// Q3.29).
template <typename V>
V elastic_rate(const ease_spec<unit_t<V>>& spec) {
    using U = unit_t<V>;
    const bool negative = spec.period < U(0);
    const V w = value_over_unit<V>(from_double<V>(6.283185307179586), negative ? -spec.period : spec.period);
    const V scaled = [&] {
        if constexpr (is_fixed_v<V>) {
            return V::from_raw(static_cast<std::int32_t>(detail::shift_round(w.raw(), spec.period_log2)));
        } else {
            return w;
        }
    }();
    return negative ? -scaled : scaled;
}

template <typename V>
unit_t<V> bounce_out(unit_t<V> s) {
    using U = unit_t<V>;
    // Penner's 7.5625·(s − c)² + k, with 7.5625 = 2.75² (beyond Q3.29's range) written as
    // (2.75·(s − c))² + k; on each piece |2.75·(s − c)| ≤ 1.
    auto piece = [&](U offset, U add) {
        U x{};
        if constexpr (is_fixed_v<U>) {
            // · 2.75 without the multiply: ⌊2.75·a + 1/2⌋ = 2a + ⌊(3a + 2)/4⌋ — operator*'s
            // rounding (half up) exactly; |a| ≤ 2^29 raw here (s and the offset in [0, 1]).
            const std::int32_t a = (s - offset).raw();
            x = U::from_raw(2 * a + ((3 * a + 2) >> 2));
        } else {
            x = (s - offset) * from_double<U>(2.75);
        }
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

// The "in" curve at x, given also x − 1 (accurate even where x ≈ 1), ÷ 2^k (k is 0 but for
// back and elastic specs that need it).
template <typename V>
unit_t<V> ease_in(const ease_spec<unit_t<V>>& spec, unit_t<V> x, unit_t<V> x_minus_1, bool in_out, int k) {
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
        // x²((c + 1)x − c) = x³ + c·x²(x − 1), c × 1.525 for in_out.
        if (k > 0) {
            // c stored ÷ 2^k is within ±2, so ±3.05 with in_out's factor: a unit, at full precision.
            U c = spec.back;
            if (in_out) {
                c = c * from_double<U>(1.525);
            }
            return shrink(x * x * x, k) + c * (x * x * x_minus_1);
        }
        // Unscaled, c (up to 4.6 for in_out) is a value, not a unit.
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
            return one_over_2_to<U>(k);
        }
        // −a·2^(10(x − 1))·sin(ω(x − 1) − φ): a at least 1 (stored ÷ 2^k), φ = ω·shift.
        const U unit_k = one_over_2_to<U>(k);
        U a = spec.amplitude;
        U phi = from_double<U>(1.5707963267948966); // shift p/4
        if (a <= unit_k) {
            a = unit_k;
        } else {
            phi = asin(unit_k / a); // shift p/(2π)·asin(1/a)
        }
        const U decay = exp2_unit<V>(times_int<V>(x_minus_1, 10));
        const V angle = scale(elastic_rate<V>(spec), x_minus_1) - widen<V>(phi);
        return -(a * decay * sin_unit<V>(angle));
    }
    }
    return x;
}

// Blender's elastic (BLI_easing_elastic_ease_*), normalised by the change: x is the phase
// (τ in Blender: s − 1 for in, −s for out, 2s − 1 for in_out), a the amplitude relative to the
// change, p the period relative to the segment, σ the sign of the change.
template <typename V>
unit_t<V> blender_elastic(const ease_spec<unit_t<V>>& spec, unit_t<V> s, unit_t<V> r, bool falling, int k) {
    using U = unit_t<V>;
    const U one(1), zero(0);
    const U unit_k = one_over_2_to<U>(k); // 1, in the scaled progress
    const U a = spec.amplitude;           // ÷ 2^k
    U x = -r;                             // the phase τ ∈ (−1, 0) (in, out) or (−1, 1) (in_out)
    if (spec.mode == ease_mode::out) {
        x = -s;
    } else if (spec.mode == ease_mode::in_out) {
        x = s - r; // 2s − 1
    }
    U f = one;                                  // Blender's f: the swing's scale
    U amp = unit_k;                             // the swing's amplitude over the change (signed), ÷ 2^k
    U phi = from_double<U>(1.5707963267948966); // the phase lag ω·shift: shift = p/4
    U change = unit_k;                          // the change, in the scaled progress
    if (spec.style == elastic_style::blender_swing) {
        // No change: Blender's amplitude ≥ |change| branch, asin(0) = 0; the swing is in value
        // units and the progress is the offset from the key.
        amp = a;
        phi = zero;
        change = zero;
    } else if (a < unit_k) {
        // elastic_blend: the amplitude's share of the change, blended to 1 at the key, where
        // |τ| < |p|/4. The period is p′·2^m (|p′| ≤ 2, and > 1 when m > 0).
        f = grow(a, k);
        const U ax = abs(x);
        const U p = abs(spec.period);
        const int m = spec.period_log2;
        if (m > 2) { // |p|/4 ≥ 2: every phase blends
            const U l = shrink(ax / p, m - 2);
            f = f * l + (one - l);
        } else if (const U quarter = shrink(p, 2 - m); ax < quarter) {
            const U l = ax / quarter; // < 1
            f = f * l + (one - l);
        }
    } else {
        phi = asin(unit_k / a); // shift = p/(2π)·asin(change/amplitude)
        amp = a;
        if (falling) {
            phi = -phi;
            amp = -a;
        }
    }
    const V rate = elastic_rate<V>(spec);
    auto swing = [&](U phase) { // amp·2^(10τ)·sin(ωτ − φ)
        return amp * exp2_unit<V>(times_int<V>(phase, 10)) * sin_unit<V>(scale(rate, phase) - widen<V>(phi));
    };
    switch (spec.mode) {
    case ease_mode::in: return -(f * swing(x));
    case ease_mode::out: return change + f * swing(x);
    case ease_mode::in_out:
        if (x < zero) {
            return -(f * from_double<U>(0.5)) * swing(x);
        }
        return change + f * from_double<U>(0.5) * swing(-x);
    }
    return s;
}

template <typename V>
unit_t<V> progress(const ease_spec<unit_t<V>>& spec, micros elapsed, micros span, bool falling) {
    using U = unit_t<V>;
    const int k = is_fixed_v<U> ? spec.scale_log2 : 0;
    if (elapsed <= 0) {
        return U(0);
    }
    const bool swings = spec.style == elastic_style::blender_swing;
    const U one = one_over_2_to<U>(k);
    if (elapsed >= span) {
        return swings ? U(0) : one; // a swing's progress is its offset from the key
    }
    U s{}, r{}; // r = 1 − s, formed directly
    unit_ratio_and_rest(elapsed, span, s, r);
    if (spec.type == ease_type::elastic && (spec.style == elastic_style::blender || swings)) {
        return blender_elastic<V>(spec, s, r, falling, k);
    }
    switch (spec.mode) {
    case ease_mode::in: return ease_in<V>(spec, s, -r, false, k);
    case ease_mode::out: return one - ease_in<V>(spec, r, -s, false, k);
    case ease_mode::in_out: {
        // ·½ as operator* rounds it (half up), without the multiply: ⌊(a + 1)/2⌋.
        auto half = [](U x) {
            if constexpr (is_fixed_v<U>) {
                return U::from_raw((x.raw() >> 1) + (x.raw() & 1));
            } else {
                return x * from_double<U>(0.5);
            }
        };
        if (2 * elapsed < span) {
            return half(ease_in<V>(spec, s + s, s - r, true, k));
        }
        return one - half(ease_in<V>(spec, r + r, r - s, true, k));
    }
    }
    return s;
}

// The largest |progress| a spec reaches, bounded from its parameters: back's x²(x − 1) is at
// most 4/27 deep (and in_out's c is 1.525 times back), elastic's swing at most its amplitude;
// the "1 −" forms add 1.
double progress_bound(ease_type type, double back, double amplitude) {
    if (type == ease_type::back) {
        return 1 + (back < 0 ? -back : back) * 1.525 * 4 / 27;
    }
    if (type == ease_type::elastic) {
        return 1 + (amplitude > 1 ? amplitude : 1);
    }
    return 1;
}

} // namespace

template <typename U>
ease_spec<U> make_ease_spec(ease_type type, ease_mode mode, double back, double amplitude, double period,
                            elastic_style style) noexcept {
    ease_spec<U> s;
    s.type = type;
    s.mode = mode;
    s.style = style;
    if constexpr (is_fixed_v<U>) {
        auto magnitude = [](double v) { return v < 0 ? -v : v; };
        // Within ±3 Q3.29 holds every number and every progress as they are; beyond, the
        // smallest power of two that brings them within ±2 (room for the "1 −" forms).
        auto scale_for = [](double need) {
            int k = 0;
            while (need > 2 && k < 24) {
                need /= 2;
                ++k;
            }
            return static_cast<std::int8_t>(k);
        };
        const bool wide = magnitude(back) > 3 || amplitude > 3;
        if (wide && (type == ease_type::back || type == ease_type::elastic)) {
            const double need = progress_bound(type, back, amplitude);
            const double stored = type == ease_type::back ? magnitude(back) : amplitude;
            s.scale_log2 = scale_for(need > stored ? need : stored);
        }
        if (type == ease_type::elastic && magnitude(period) > 3) {
            s.period_log2 = scale_for(magnitude(period));
        }
    }
    const double k = static_cast<double>(std::int64_t{1} << s.scale_log2);
    const double m = static_cast<double>(std::int64_t{1} << s.period_log2);
    s.back = from_double<U>(back / k);
    s.amplitude = from_double<U>(amplitude / k);
    s.period = from_double<U>(period / m);
    return s;
}

template <typename U>
ease_spec<double> ease_spec_in_double(const ease_spec<U>& e) noexcept {
    const double k = static_cast<double>(std::int64_t{1} << e.scale_log2);
    const double m = static_cast<double>(std::int64_t{1} << e.period_log2);
    return {e.type, e.mode, to_double(e.back) * k, to_double(e.amplitude) * k, to_double(e.period) * m, e.style};
}

template <typename V>
unit_t<V> ease_progress(const ease_spec<unit_t<V>>& spec, micros elapsed, micros span, bool falling) noexcept {
    if constexpr (std::is_same_v<V, float>) {
        const ease_spec<double> wide = ease_spec_in_double(spec);
        return static_cast<float>(progress<double>(wide, elapsed, span, falling));
    } else {
        return progress<V>(spec, elapsed, span, falling);
    }
}

template float ease_progress<float>(const ease_spec<float>&, micros, micros, bool) noexcept;
template double ease_progress<double>(const ease_spec<double>&, micros, micros, bool) noexcept;
template q3_29 ease_progress<q16_16>(const ease_spec<q3_29>&, micros, micros, bool) noexcept;
template ease_spec<float> make_ease_spec<float>(ease_type, ease_mode, double, double, double, elastic_style) noexcept;
template ease_spec<double> make_ease_spec<double>(ease_type, ease_mode, double, double, double, elastic_style) noexcept;
template ease_spec<q3_29> make_ease_spec<q3_29>(ease_type, ease_mode, double, double, double, elastic_style) noexcept;
template ease_spec<double> ease_spec_in_double<float>(const ease_spec<float>&) noexcept;
template ease_spec<double> ease_spec_in_double<double>(const ease_spec<double>&) noexcept;
template ease_spec<double> ease_spec_in_double<q3_29>(const ease_spec<q3_29>&) noexcept;

} // namespace kr::core
