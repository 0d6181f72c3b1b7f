// The number family of a channel value type, and the mixed operations curves need.
//
// A curve is evaluated in two kinds of number: VALUES (what a channel carries: degrees, µs,
// brightness) and UNIT quantities (curve parameters in [0, 1] and a little beyond, weights,
// quaternion components). For float and double both are the same type. For fixed point the
// value is Q16.16 (range ±32768) and the unit is Q3.29 (2^−29 steps), so a parameter keeps 13
// more bits than a value; `scale(value, unit)` multiplies across the two formats.
#pragma once

#include <cstdint>

#include "kr/core/number/fixed.hpp"
#include "kr/core/number/scalar.hpp"
#include "kr/core/time.hpp"

namespace kr::core {

template <typename V>
struct numeric_family {
    using value = V;
    using unit = V;
};
template <>
struct numeric_family<q16_16> {
    using value = q16_16;
    using unit = q3_29;
};

/// The unit (parameter/quaternion) type that goes with value type V.
template <typename V>
using unit_t = typename numeric_family<V>::unit;

/// v · w for a value v and a unit-type weight w (round half up, saturating for fixed).
template <typename V>
[[nodiscard]] constexpr V scale(V v, unit_t<V> w) noexcept {
    if constexpr (is_fixed_v<V>) {
        const std::int64_t p = detail::mul32x32(v.raw(), w.raw());
        return V::from_raw(detail::saturate32(detail::shift_round(p, unit_t<V>::frac_bits)));
    } else {
        return v * w;
    }
}

namespace detail {

/// What muldiv_round_wide returns for a quotient beyond 32 bits: far past any Q-format raw
/// value, with the quotient's sign, so a sum with one saturates the right way.
inline constexpr std::int64_t muldiv_beyond = std::int64_t{1} << 40;

/// round(x · num / den) for den > 0 and |x| < 2^32 (the difference of two 32-bit raw values),
/// without 64-bit division, as a 64-bit integer: exact when the quotient fits 32 bits, else
/// ±muldiv_beyond. Rounding: half away from zero. Spans over 31 bits are halved together first
/// (the ratio kept to ~2^−31 relative), which needs |num| < den·2^31.
constexpr std::int64_t muldiv_round_wide(std::int64_t x, std::int64_t num, std::int64_t den) noexcept {
    while (den > INT32_MAX || num > INT32_MAX || num < -INT32_MAX) {
        den >>= 1;
        num /= 2;
    }
    if (den <= 0) {
        return x;
    }
    const std::int64_t p = x * num; // |x| < 2^32, |num| < 2^31: within 63 bits
    const bool negative = p < 0;
    const std::uint64_t mag = negative ? 0 - static_cast<std::uint64_t>(p) : static_cast<std::uint64_t>(p);
    const auto d = udiv64_32(mag, static_cast<std::uint32_t>(den));
    if (d.overflow) {
        return negative ? -muldiv_beyond : muldiv_beyond;
    }
    std::int64_t q = d.quotient;
    if (static_cast<std::uint64_t>(d.remainder) * 2 >= static_cast<std::uint64_t>(den)) {
        ++q;
    }
    return negative ? -q : q;
}

/// round(x · num / den) as muldiv_round_wide, saturated to int32.
constexpr std::int32_t muldiv_round(std::int32_t x, std::int64_t num, std::int64_t den) noexcept {
    return saturate32(muldiv_round_wide(x, num, den));
}

/// a + d for a raw value a and a wide step d, saturated: a step between two raw values can need
/// 33 bits even when the sum fits 32.
constexpr std::int32_t add_wide(std::int32_t a, std::int64_t d) noexcept { return saturate32(a + d); }

/// a + d for raw values, saturated: the 32-bit sum and its overflow flag (no 64-bit
/// arithmetic, which a Cortex-M0 does in several instructions).
[[gnu::always_inline]] constexpr std::int32_t add_saturated(std::int32_t a, std::int32_t d) noexcept {
    std::int32_t sum = 0;
    if (__builtin_add_overflow(a, d, &sum)) {
        return d > 0 ? INT32_MAX : INT32_MIN;
    }
    return sum;
}

/// b − a of two raw values, exactly (33 bits).
constexpr std::int64_t wide_difference(std::int32_t b, std::int32_t a) noexcept {
    return static_cast<std::int64_t>(b) - a;
}

} // namespace detail

/// num / den in the unit type U (den > 0); exact rounding (and saturation) for fixed.
template <typename U>
[[nodiscard]] constexpr U unit_ratio(micros num, micros den) noexcept {
    if constexpr (is_fixed_v<U>) {
        return U::from_raw(detail::muldiv_round(U::one_raw, num, den));
    } else {
        return static_cast<U>(static_cast<double>(num) / static_cast<double>(den));
    }
}

/// num/den and (den − num)/den in the unit type U (0 < num < den), each exactly as unit_ratio
/// rounds it; in fixed point with one division where den < 2^31 (a Cortex-M0 divides 64 by 32
/// bits in software): the complement's quotient and remainder follow from the first's.
template <typename U>
constexpr void unit_ratio_and_rest(micros num, micros den, U& ratio, U& rest) noexcept {
    if constexpr (is_fixed_v<U>) {
        if (num > 0 && num < den && den <= INT32_MAX) {
            // Q = one·num = q·den + m, so one·(den − num) = (one − q − 1)·den + (den − m) when
            // m > 0, and (one − q)·den when m = 0. Each rounds half up on its remainder, as
            // muldiv_round does for positive quotients.
            const auto d = static_cast<std::uint32_t>(den);
            const detail::udiv_result q =
                detail::udiv64_32(static_cast<std::uint64_t>(num) << U::frac_bits, d); // < d·2^32: no overflow
            const std::uint32_t one = std::uint32_t{1} << U::frac_bits;
            const std::uint32_t q_rest = q.remainder > 0 ? one - q.quotient - 1 : one - q.quotient;
            const std::uint32_t m_rest = q.remainder > 0 ? d - q.remainder : 0;
            ratio = U::from_raw(static_cast<std::int32_t>(q.quotient + (std::uint64_t{q.remainder} * 2 >= d ? 1 : 0)));
            rest = U::from_raw(static_cast<std::int32_t>(q_rest + (std::uint64_t{m_rest} * 2 >= d ? 1 : 0)));
            return;
        }
    }
    ratio = unit_ratio<U>(num, den);
    rest = unit_ratio<U>(den - num, den);
}

/// num / den as the parameter type of value family V.
template <typename V>
[[nodiscard]] constexpr unit_t<V> time_ratio(micros num, micros den) noexcept {
    return unit_ratio<unit_t<V>>(num, den);
}

/// The value on the line through (0, a) and (den, b) at num: a + (b − a)·num/den. For fixed
/// point the difference is kept in 33 bits (two values in range can be further apart than the
/// range) and the product and quotient are exact before one final rounding and saturation;
/// floating point uses (1 − s)·a + s·b, which is exact at both ends.
template <typename V>
[[nodiscard]] constexpr V lerp_time(V a, V b, micros num, micros den) noexcept {
    if constexpr (is_fixed_v<V>) {
        return V::from_raw(
            detail::add_wide(a.raw(), detail::muldiv_round_wide(detail::wide_difference(b.raw(), a.raw()), num, den)));
    } else {
        const V s = static_cast<V>(static_cast<double>(num) / static_cast<double>(den));
        return (V(1) - s) * a + s * b;
    }
}

/// (1 − s)·a + s·b for a unit-type parameter s. Fixed point: a + (b − a)·s with the difference
/// in 33 bits, so the only saturation is of a result beyond the range.
template <typename V>
[[nodiscard]] constexpr V lerp(V a, V b, unit_t<V> s) noexcept {
    if constexpr (is_fixed_v<V>) {
        // |b − a| < 2^32 and |s| ≤ 2^31 raw: the product stays within 63 bits.
        const std::int64_t p = detail::mul_wide32(detail::wide_difference(b.raw(), a.raw()), s.raw());
        return V::from_raw(detail::add_wide(a.raw(), detail::shift_round(p, unit_t<V>::frac_bits)));
    } else {
        return (V(1) - s) * a + s * b;
    }
}

/// a + (b − a)·s·2^log2 for a unit-type parameter s stored ÷ 2^log2 (a scaled ease's progress,
/// which can leave the unit type's range). Fixed point rounds once, as lerp; floating point's
/// log2 is 0.
template <typename V>
[[nodiscard]] constexpr V lerp_scaled(V a, V b, unit_t<V> s, int log2) noexcept {
    if constexpr (is_fixed_v<V>) {
        const std::int64_t p = detail::mul_wide32(detail::wide_difference(b.raw(), a.raw()), s.raw());
        return V::from_raw(detail::add_wide(a.raw(), detail::shift_round(p, unit_t<V>::frac_bits - log2)));
    } else {
        if (log2 == 0) {
            return (V(1) - s) * a + s * b;
        }
        return a + (b - a) * s * static_cast<V>(std::int64_t{1} << log2);
    }
}

/// a + s·2^log2 for a unit-type s stored ÷ 2^log2 (an offset in value units), rounded once.
template <typename V>
[[nodiscard]] constexpr V add_scaled(V a, unit_t<V> s, int log2) noexcept {
    if constexpr (is_fixed_v<V>) {
        return V::from_raw(
            detail::add_wide(a.raw(), detail::shift_round(s.raw(), unit_t<V>::frac_bits - V::frac_bits - log2)));
    } else {
        return a + s * static_cast<V>(std::int64_t{1} << log2);
    }
}

} // namespace kr::core
