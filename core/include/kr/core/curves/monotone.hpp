// A monotone cubic through the keys (PCHIP: Fritsch–Carlson, with the Fritsch–Butland weights
// and end conditions SciPy's PchipInterpolator uses): C1, and it never overshoots — between two
// keys it stays between their values, and where the keys turn (a local extreme) its slope is 0.
//
// Segment [t1, t2], span h = t2 − t1, values p1, p2, tangents T1, T2 in value units over the
// span (slope × h), s = (t − t1)/h:
//   p(s) = p1 + (p2 − p1)·(3s² − 2s³) + T1·(s³ − 2s² + s) + T2·(s³ − s²)     (cubic Hermite)
// The slope at an inner key k, from the secants d = Δ/h of its two segments: 0 where they differ
// in sign (or one is 0), else their weighted harmonic mean with w1 = 2h_k + h_{k−1},
// w2 = h_k + 2h_{k−1}: m = (w1 + w2)/(w1/d_{k−1} + w2/d_k). At the first key (the last by symmetry):
// m = ((2h₀ + h₁)d₀ − h₀d₁)/(h₀ + h₁), 0 if its sign differs from d₀, 3d₀ if d₀ and d₁ differ in
// sign and |m| > 3|d₀|. Two keys: the straight line.
//
// Every quantity is a value scaled by a ratio of times, so fixed point never divides by a
// time: values stay Q16.16, ratios come from 64-bit microsecond arithmetic.
#pragma once

#include "kr/core/number/numeric.hpp"
#include "kr/core/time.hpp"

namespace kr::core {

namespace detail {

/// v · num / den (den > 0), rounded and saturated in fixed point.
template <typename V>
[[nodiscard]] constexpr V scale_by_times(V v, micros num, micros den) noexcept {
    if constexpr (is_fixed_v<V>) {
        return V::from_raw(muldiv_round(v.raw(), num, den));
    } else {
        return v * static_cast<V>(static_cast<double>(num) / static_cast<double>(den));
    }
}

/// n / d for values of one sign, as a unit-type ratio (rounded in fixed point).
template <typename V>
[[nodiscard]] constexpr unit_t<V> ratio_of(V n, V d) noexcept {
    if constexpr (is_fixed_v<V>) {
        const std::int64_t num = n.raw() < 0 ? -static_cast<std::int64_t>(n.raw()) : n.raw();
        const std::int64_t den = d.raw() < 0 ? -static_cast<std::int64_t>(d.raw()) : d.raw();
        return unit_t<V>::from_raw(muldiv_round(unit_t<V>::one_raw, num, den));
    } else {
        return n / d;
    }
}

template <typename V>
[[nodiscard]] constexpr int sign_of(V v) noexcept {
    return v > V(0) ? 1 : (v < V(0) ? -1 : 0);
}

/// The harmonic mean (w1 + w2)/(w1/a + w2/b) of a and b of one sign, w1 : w2 = (2h + g) : (h + 2g).
template <typename V>
[[nodiscard]] constexpr V weighted_harmonic(V a, V b, micros g, micros h) noexcept {
    // = a·b / (W1·b + W2·a) with W1 = w1/(w1 + w2), W2 = w2/(w1 + w2): a value times a ratio
    // in (0, 3], so nothing leaves the value range.
    const micros w1 = 2 * h + g, w2 = h + 2 * g;
    const V denominator = scale(b, time_ratio<V>(w1, w1 + w2)) + scale(a, time_ratio<V>(w2, w1 + w2));
    if (denominator == V(0)) {
        return V(0);
    }
    // The smaller one times a ratio in (0, 3] (a, b and the denominator share a sign): the
    // ratio's rounding then costs the least, and in fixed point the ratio is a unit-type
    // quotient (Q3.29: 13 more bits than a value's).
    const bool a_larger = (a > V(0) ? a : -a) >= (b > V(0) ? b : -b);
    return a_larger ? scale(b, ratio_of(a, denominator)) : scale(a, ratio_of(b, denominator));
}

/// The slope at an inner key between a segment of change `before` over span g and one of change
/// `after` over span h, as a change over `span`. Worked at the shorter of g and h (both secants
/// then stay within their changes; the result is at most three times the smaller secant, so
/// nothing saturates in fixed point).
template <typename V>
[[nodiscard]] constexpr V pchip_inner(V before, micros g, V after, micros h, micros span) noexcept {
    if (sign_of(before) * sign_of(after) <= 0) {
        return V(0); // a turn, or flat on one side: a local extreme
    }
    const micros ref = g < h ? g : h;
    const V a = scale_by_times(before, ref, g), b = scale_by_times(after, ref, h);
    return scale_by_times(weighted_harmonic(a, b, g, h), span, ref);
}

/// The slope at an end key, as a change over its segment's span h0 (SciPy's three-point rule):
/// `delta` the end segment's change, `next` the neighbouring segment's change over span h1.
template <typename V>
[[nodiscard]] constexpr V pchip_end(V delta, V next, micros h0, micros h1) noexcept {
    // ((2h₀ + h₁)·d₀ − h₀·d₁)/(h₀ + h₁) · h₀ = Δ₀·(2h₀ + h₁)/(h₀ + h₁) − Δ₁·h₀²/((h₀ + h₁)·h₁)
    const V m = scale_by_times(delta, 2 * h0 + h1, h0 + h1) - scale_by_times(next, h0 * h0, (h0 + h1) * h1);
    if (sign_of(m) != sign_of(delta)) {
        return V(0);
    }
    const V three = delta + delta + delta;
    if (sign_of(delta) != sign_of(next) && (m > V(0) ? m > three : m < three)) {
        return three;
    }
    return m;
}

} // namespace detail

/// The Hermite tangents T1, T2 of a segment of span h and change `delta` (as changes over h),
/// from the changes of its neighbouring segments: `before` over g (when has_before) and `after`
/// over f (when has_after). Two keys alone: the straight line. The fitter (scalar_fit.cpp) calls
/// this in double for the very tangents the sampler uses.
template <typename V>
constexpr void monotone_tangents(V before, V delta, V after, micros g, micros h, micros f, bool has_before,
                                 bool has_after, V& tangent1, V& tangent2) noexcept {
    tangent1 = tangent2 = delta;
    if (has_before || has_after) {
        tangent1 = has_before ? detail::pchip_inner(before, g, delta, h, h) : detail::pchip_end(delta, after, h, f);
        tangent2 = has_after ? detail::pchip_inner(delta, h, after, f, h)
                             : detail::pchip_end(delta, before, h, g); // the first key's rule, mirrored
    }
}

/// The monotone cubic on segment [t1, t2] between p1 and p2, with the neighbouring keys
/// (t0, p0) before and (t3, p3) after when they exist (has_before / has_after).
template <typename V>
[[nodiscard]] constexpr V monotone_cubic(V p0, V p1, V p2, V p3, micros t0, micros t1, micros t2, micros t3,
                                         bool has_before, bool has_after, micros t) noexcept {
    const micros h = t2 - t1;
    const micros g = t1 - t0, f = t3 - t2; // the neighbouring segments' spans (where they exist)
    const unit_t<V> s = time_ratio<V>(t - t1, h);
    const unit_t<V> s2 = s * s, s3 = s2 * s;
    const unit_t<V> h01 = s2 + s2 + s2 - (s3 + s3); // 3s² − 2s³
    const unit_t<V> h10 = s3 - (s2 + s2) + s;       // s³ − 2s² + s
    const unit_t<V> h11 = s3 - s2;                  // s³ − s²
    if constexpr (is_fixed_v<V>) {
        // Two values in range can differ by twice the range, and a tangent is up to three times
        // a change: the tangents are worked out on eighths of the changes (which Q16.16 holds
        // for keys within ±30000, tangents and all), the sum is formed in 64 bits, and only
        // the result is rounded. The eighths cost 3 bits of the tangents, which reach the
        // value through h10, h11 ≤ 4/27: under 2e-5 of a unit.
        constexpr int shift = 3;
        auto eighth = [](std::int64_t change) {
            return V::from_raw(detail::saturate32(detail::shift_round(change, shift)));
        };
        const std::int64_t delta = detail::wide_difference(p2.raw(), p1.raw());
        V tangent1{}, tangent2{};
        monotone_tangents(eighth(detail::wide_difference(p1.raw(), p0.raw())), eighth(delta),
                          eighth(detail::wide_difference(p3.raw(), p2.raw())), g, h, f, has_before, has_after, tangent1,
                          tangent2);
        // |delta| < 2^32 times h01 ≤ 2^29; tangents < 2^31 times |h10|, |h11| < 2^27, times 8: < 2^63.
        const std::int64_t sum = delta * h01.raw() + ((static_cast<std::int64_t>(tangent1.raw()) * h10.raw() +
                                                       static_cast<std::int64_t>(tangent2.raw()) * h11.raw())
                                                      << shift);
        return V::from_raw(detail::add_wide(p1.raw(), detail::shift_round(sum, unit_t<V>::frac_bits)));
    } else {
        const V delta = p2 - p1;
        V tangent1{}, tangent2{};
        monotone_tangents(p1 - p0, delta, p3 - p2, g, h, f, has_before, has_after, tangent1, tangent2);
        return p1 + scale(delta, h01) + scale(tangent1, h10) + scale(tangent2, h11);
    }
}

} // namespace kr::core
