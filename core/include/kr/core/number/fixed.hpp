// Fixed-point numbers in Q formats on a 32-bit signed raw value.
//
// fixed<Frac> stores value = raw · 2^−Frac in an int32. The formats keyrig uses:
//   q16_16 = fixed<16>: range [−32768, 32768), step 1.5e−5 — channel values, times, degrees.
//   q3_29  = fixed<29>: range [−4, 4),         step 1.9e−9 — unit quantities: quaternion
//            components, matrix entries, curve parameters, and angles in radians (π fits).
//
// Rounding and saturation, stated once for every operation:
//   - +, −, unary −: exact, saturating to [INT32_MIN, INT32_MAX] raw.
//   - ×: the exact 64-bit product shifted right with round-half-up (ties toward +∞), saturating.
//   - ÷: rounded to nearest, ties away from zero, saturating; x ÷ 0 saturates to the sign of x
//        (0 ÷ 0 = 0). Division uses a 32-bit shift-subtract loop, never a 64-bit '/'.
//   - from_double: nearest, ties away from zero, saturating; NaN becomes 0.
//   - convert between formats: nearest (round-half-up), saturating.
// All of it is constexpr, allocation-free and exception-free.
#pragma once

#include <compare>
#include <cstdint>

#include "kr/core/number/wide_int.hpp"

namespace kr::core {

template <int Frac>
class fixed {
    static_assert(Frac >= 1 && Frac <= 30, "fixed<Frac>: Frac must be in [1, 30]");

public:
    static constexpr int frac_bits = Frac;
    static constexpr std::int32_t one_raw = std::int32_t{1} << Frac;

    constexpr fixed() noexcept = default;

    /// An integer value, saturating.
    constexpr explicit fixed(int v) noexcept : m_raw(detail::saturate32(static_cast<std::int64_t>(v) * one_raw)) {}

    [[nodiscard]] static constexpr fixed from_raw(std::int32_t raw) noexcept {
        fixed f;
        f.m_raw = raw;
        return f;
    }

    /// Nearest representable value (ties away from zero), saturating; NaN gives 0.
    [[nodiscard]] static constexpr fixed from_double(double v) noexcept {
        if (!(v == v)) {
            return fixed{};
        }
        const double scaled = v * static_cast<double>(one_raw);
        if (scaled >= 2147483647.0) {
            return from_raw(INT32_MAX);
        }
        if (scaled <= -2147483648.0) {
            return from_raw(INT32_MIN);
        }
        const double rounded = scaled >= 0 ? scaled + 0.5 : scaled - 0.5;
        return from_raw(detail::saturate32(static_cast<std::int64_t>(rounded)));
    }

    /// Another Q format, rounded to nearest (round-half-up) and saturated.
    template <int OtherFrac>
    [[nodiscard]] static constexpr fixed convert(fixed<OtherFrac> other) noexcept {
        return from_raw(detail::saturate32(detail::shift_round(other.raw(), OtherFrac - Frac)));
    }

    [[nodiscard]] constexpr std::int32_t raw() const noexcept { return m_raw; }
    [[nodiscard]] constexpr double to_double() const noexcept {
        return static_cast<double>(m_raw) / static_cast<double>(one_raw);
    }
    [[nodiscard]] constexpr float to_float() const noexcept { return static_cast<float>(to_double()); }

    [[nodiscard]] static constexpr fixed max() noexcept { return from_raw(INT32_MAX); }
    [[nodiscard]] static constexpr fixed lowest() noexcept { return from_raw(INT32_MIN); }
    [[nodiscard]] static constexpr fixed epsilon() noexcept { return from_raw(1); }

    // Inline always: with -Os a Cortex-M0 build otherwise calls each of these out of line, and
    // the call costs more than the operation. The sums saturate by the overflow flag, without
    // 64-bit arithmetic.
    [[gnu::always_inline]] friend constexpr fixed operator+(fixed a, fixed b) noexcept {
        std::int32_t sum = 0;
        if (__builtin_add_overflow(a.m_raw, b.m_raw, &sum)) {
            return b.m_raw > 0 ? max() : lowest();
        }
        return from_raw(sum);
    }
    [[gnu::always_inline]] friend constexpr fixed operator-(fixed a, fixed b) noexcept {
        std::int32_t difference = 0;
        if (__builtin_sub_overflow(a.m_raw, b.m_raw, &difference)) {
            return b.m_raw < 0 ? max() : lowest();
        }
        return from_raw(difference);
    }
    [[gnu::always_inline]] friend constexpr fixed operator-(fixed a) noexcept {
        return a.m_raw == INT32_MIN ? max() : from_raw(-a.m_raw);
    }
    [[gnu::always_inline]] friend constexpr fixed operator*(fixed a, fixed b) noexcept {
        const std::int64_t p = detail::mul32x32(a.m_raw, b.m_raw); // no 64-bit multiply call on the M0
        return from_raw(detail::saturate32(detail::shift_round(p, Frac)));
    }
    friend constexpr fixed operator/(fixed a, fixed b) noexcept {
        const bool negative = (a.m_raw < 0) != (b.m_raw < 0);
        const std::uint64_t num = static_cast<std::uint64_t>(magnitude(a.m_raw)) << Frac;
        const std::uint32_t den = magnitude(b.m_raw);
        if (den == 0) {
            return a.m_raw == 0 ? fixed{} : (a.m_raw > 0 ? max() : lowest());
        }
        const detail::udiv_result d = detail::udiv64_32(num, den);
        if (d.overflow) {
            return negative ? lowest() : max();
        }
        // Round half away from zero: remainder >= den/2.
        std::uint64_t q = d.quotient;
        if (static_cast<std::uint64_t>(d.remainder) * 2 >= den) {
            ++q;
        }
        const std::int64_t s = negative ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
        return from_raw(detail::saturate32(s));
    }

    constexpr fixed& operator+=(fixed b) noexcept { return *this = *this + b; }
    constexpr fixed& operator-=(fixed b) noexcept { return *this = *this - b; }
    constexpr fixed& operator*=(fixed b) noexcept { return *this = *this * b; }
    constexpr fixed& operator/=(fixed b) noexcept { return *this = *this / b; }

    [[gnu::always_inline]] friend constexpr std::strong_ordering operator<=>(fixed a, fixed b) noexcept {
        return a.m_raw <=> b.m_raw;
    }
    [[gnu::always_inline]] friend constexpr bool operator==(fixed a, fixed b) noexcept { return a.m_raw == b.m_raw; }

private:
    static constexpr std::uint32_t magnitude(std::int32_t v) noexcept {
        return v < 0 ? 0u - static_cast<std::uint32_t>(v) : static_cast<std::uint32_t>(v);
    }

    std::int32_t m_raw = 0;
};

using q16_16 = fixed<16>;
using q3_29 = fixed<29>;

template <typename T>
inline constexpr bool is_fixed_v = false;
template <int Frac>
inline constexpr bool is_fixed_v<fixed<Frac>> = true;

} // namespace kr::core
