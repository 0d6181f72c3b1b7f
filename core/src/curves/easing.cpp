#include "kr/core/curves/easing.hpp"

#include "kr/core/number/fixed_math.hpp"

namespace kr::core {
namespace {

// Unit ↔ value conversions (identity for floating point; Q3.29 ↔ Q16.16 for fixed).
template <typename V>
V wide(unit_t<V> u) {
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

template <typename V>
unit_t<V> ease_in(const ease_spec<unit_t<V>>& spec, unit_t<V> s, bool in_out) {
    using U = unit_t<V>;
    const U one(1);
    switch (spec.type) {
    case ease_type::sine: return one - cos(s * from_double<U>(1.5707963267948966));
    case ease_type::quad: return s * s;
    case ease_type::cubic: return s * s * s;
    case ease_type::quart: return (s * s) * (s * s);
    case ease_type::quint: return (s * s) * (s * s) * s;
    case ease_type::expo:
        if (s <= U(0)) {
            return U(0);
        }
        return narrow<V>(exp2(wide<V>(s) * V(10) - V(10)));
    case ease_type::circ: return one - sqrt(one - s * s);
    case ease_type::back: {
        const U c = in_out ? spec.back * from_double<U>(1.525) : spec.back;
        return s * s * ((c + one) * s - c);
    }
    case ease_type::bounce: return one - bounce_out<V>(one - s);
    case ease_type::elastic: {
        if (s <= U(0)) {
            return U(0);
        }
        if (s >= one) {
            return one;
        }
        U a = spec.amplitude;
        const U p = spec.period;
        const U two_pi_over_p = narrow<V>(from_double<V>(6.283185307179586) / wide<V>(p));
        U shift;
        if (a <= one) {
            a = one;
            shift = p * from_double<U>(0.25);
        } else {
            shift = p * from_double<U>(1 / 6.283185307179586) * asin(one / a);
        }
        const U decay = narrow<V>(exp2(wide<V>(s - one) * V(10)));
        // The angle reaches 2π/p, beyond Q3.29's range for short periods: compute it wide.
        const V angle = wide<V>(s - one - shift) * wide<V>(two_pi_over_p);
        return -(a * decay * narrow<V>(sin(angle)));
    }
    }
    return s;
}

} // namespace

template <typename V>
unit_t<V> ease_progress(const ease_spec<unit_t<V>>& spec, unit_t<V> s) noexcept {
    using U = unit_t<V>;
    const U one(1);
    if (s <= U(0)) {
        return U(0);
    }
    if (s >= one) {
        return one;
    }
    const U half = from_double<U>(0.5);
    const U two(2);
    switch (spec.mode) {
    case ease_mode::in: return ease_in<V>(spec, s, false);
    case ease_mode::out: return one - ease_in<V>(spec, one - s, false);
    case ease_mode::in_out:
        if (s < half) {
            return ease_in<V>(spec, two * s, true) * half;
        }
        return one - ease_in<V>(spec, two - two * s, true) * half;
    }
    return s;
}

template float ease_progress<float>(const ease_spec<float>&, float) noexcept;
template double ease_progress<double>(const ease_spec<double>&, double) noexcept;
template q3_29 ease_progress<q16_16>(const ease_spec<q3_29>&, q3_29) noexcept;

} // namespace kr::core
