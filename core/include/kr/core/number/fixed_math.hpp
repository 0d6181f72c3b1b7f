// Elementary functions on fixed<Frac> with stated accuracy, no tables, no 64-bit division.
//
// Accuracy (error of the returned raw value against the exact function of the exact input,
// in LSB of the result format, measured by tests/core/fixed_math_test.cpp against long double
// over sweeps of the whole input domain):
//   sqrt         correctly rounded (≤ 0.5 LSB, ties impossible)
//   sin, cos     ≤ 2 LSB     (any input: reduction modulo π/2 uses a 62-bit π/2)
//   atan2        ≤ 4 LSB     result in (−π, π]; atan2(0, 0) = 0
//   acos         ≤ 8 LSB     input clamped to [−1, 1]; result in [0, π]
//   asin         ≤ 8 LSB     input clamped to [−1, 1]; result in [−π/2, π/2]
//   hypot        correctly rounded (2, 3 or 4 arguments)
// Internally every function works in Q31 (units of 2^−31) on 64-bit integers: Taylor
// polynomials on |r| ≤ π/4 (sin/cos) and |z| ≤ tan(π/8) (atan) whose truncation error is far
// below 2^−31, so the only visible error is the final rounding to Frac bits.
// Functions whose result can reach π need Frac ≤ 29 (π does not fit in Q2.30).
#pragma once

#include "kr/core/number/fixed.hpp"

namespace kr::core {

/// Square root, correctly rounded. Negative inputs return 0.
template <int Frac>
[[nodiscard]] fixed<Frac> sqrt(fixed<Frac> x) noexcept;

/// Sine of an angle in radians (any representable angle).
template <int Frac>
[[nodiscard]] fixed<Frac> sin(fixed<Frac> x) noexcept;

/// Cosine of an angle in radians (any representable angle).
template <int Frac>
[[nodiscard]] fixed<Frac> cos(fixed<Frac> x) noexcept;

/// Angle of the point (x, y) in radians, in (−π, π]; atan2(0, 0) = 0.
template <int Frac>
[[nodiscard]] fixed<Frac> atan2(fixed<Frac> y, fixed<Frac> x) noexcept;

/// Arc cosine in radians, [0, π]; inputs outside [−1, 1] are clamped.
template <int Frac>
[[nodiscard]] fixed<Frac> acos(fixed<Frac> x) noexcept;

/// Arc sine in radians, [−π/2, π/2]; inputs outside [−1, 1] are clamped.
template <int Frac>
[[nodiscard]] fixed<Frac> asin(fixed<Frac> x) noexcept;

/// 2^x, rounded (≤ 2 LSB below 1; relative 2^−30 above), saturating; 0 once 2^x < ½ LSB.
template <int Frac>
[[nodiscard]] fixed<Frac> exp2(fixed<Frac> x) noexcept;

/// sin, cos and 2^x of an argument in one Q format with the result in another: e.g. an angle
/// beyond ±4 rad held in Q16.16 whose sine is wanted at Q3.29 precision. Same accuracy as
/// above, in LSB of the result format.
template <int Out, int In>
[[nodiscard]] fixed<Out> sin_as(fixed<In> x) noexcept;
template <int Out, int In>
[[nodiscard]] fixed<Out> cos_as(fixed<In> x) noexcept;
template <int Out, int In>
[[nodiscard]] fixed<Out> exp2_as(fixed<In> x) noexcept;

/// √(a² + b²), √(a² + b² + c²), √(a² + b² + c² + d²), correctly rounded and saturating. The
/// squares are summed exactly in 64 bits: squaring in the Q format first would flush every
/// component below 2^(−Frac/2) to zero (below 0.004 in Q16.16) and ruin lengths of short vectors.
template <int Frac>
[[nodiscard]] fixed<Frac> hypot(fixed<Frac> a, fixed<Frac> b) noexcept;
template <int Frac>
[[nodiscard]] fixed<Frac> hypot(fixed<Frac> a, fixed<Frac> b, fixed<Frac> c) noexcept;
template <int Frac>
[[nodiscard]] fixed<Frac> hypot(fixed<Frac> a, fixed<Frac> b, fixed<Frac> c, fixed<Frac> d) noexcept;

/// |x|, saturating (|lowest| = max).
template <int Frac>
[[nodiscard]] constexpr fixed<Frac> abs(fixed<Frac> x) noexcept {
    return x.raw() < 0 ? -x : x;
}

} // namespace kr::core
