// Quaternion Catmull–Rom at the cost of a few multiply-adds: each segment's curve (the exact
// Barry–Goldman SLERP pyramid of slerp.hpp) is fitted once, when the keys are prepared, by
// polynomials in time — per piece of the segment, one per component w, x, y, z, interpolating
// the pyramid at Chebyshev nodes — and the fit is CERTIFIED there: evaluated in the number type
// itself at 8·(degree + 1) + 1 evenly spaced points of every piece and compared with the pyramid
// in double. Only a fit within the type's tolerance is used; a segment without one (its curve
// too wild for the degree, or jumping where a slerp of the pyramid switches to the other short
// arc) is sampled through the pyramid, exactly as before. docs/math.md has the bound.
//
// Sampling a fitted segment: the piece and its local time u ∈ [−1, 1] from the time ratio,
// Horner in u for the four components, and one Newton step towards unit length instead of a
// square root and four divisions (the fit is unit to within its tolerance, so the step leaves
// an error of 3/8 of its square).
#pragma once

#include <cstdint>

#include "kr/core/geometry/quat.hpp"
#include "kr/core/number/numeric.hpp"

namespace kr::core {

/// Degree, pieces per segment and certified tolerance (radians of rotation from the exact
/// pyramid) of the fit in unit type U: half of each type's accuracy bound in the tests.
template <typename U>
struct quat_fit_traits { // fixed point (Q3.29): the fewest multiplies per sample (docs/math.md)
    static constexpr bool enabled = true;
    static constexpr int degree = 3;
    static constexpr int pieces = 4;
    static constexpr double tolerance_rad = 5e-5;
};
template <>
struct quat_fit_traits<float> {
    static constexpr bool enabled = true;
    static constexpr int degree = 7;
    static constexpr int pieces = 2;
    static constexpr double tolerance_rad = 2e-6;
};
template <>
struct quat_fit_traits<double> {
#if defined(KR_CORE_COMPACT) && KR_CORE_COMPACT
    // Small microcontrollers keep no double fits (768 bytes a key): double is only a reference
    // there, and samples through the pyramid.
    static constexpr bool enabled = false;
    static constexpr int degree = 0;
    static constexpr int pieces = 1;
#else
    static constexpr bool enabled = true;
    static constexpr int degree = 11;
    static constexpr int pieces = 2;
#endif
    static constexpr double tolerance_rad = 5e-11;
};

/// One segment's fit: coef[piece][component][k] multiplies u^k, components w, x, y, z.
/// Fixed point also keeps the segment's time ratio as a multiply: pieces·elapsed/span in Q29 is
/// (elapsed · ratio_scale) >> ratio_shift, to within 1 LSB, without a 64-bit division per sample
/// (ratio_scale 0: a span beyond 2^31 µs, divided instead).
template <typename U>
struct quat_fit {
    static constexpr int degree = quat_fit_traits<U>::degree;
    static constexpr int pieces = quat_fit_traits<U>::pieces;
    U coef[pieces][4][degree + 1]{};
    std::uint32_t ratio_scale = 0;
    std::uint8_t ratio_shift = 0;
    bool valid = false; ///< certified; otherwise the segment is sampled through the pyramid
};

/// The fit of the Catmull–Rom segment [t1, t2] with neighbours q0 (at t0) and q3 (at t3), as
/// quat_catmull_rom evaluates it; valid only if certified.
template <typename U>
[[nodiscard]] quat_fit<U> make_quat_fit(quat<U> q0, quat<U> q1, quat<U> q2, quat<U> q3, micros t0, micros t1, micros t2,
                                        micros t3) noexcept;

/// The fit of the slerp segment from q1 (at t1) to q2 (at t2), the short arc as slerp takes it;
/// valid only if certified. Fixed point fits slerp segments too (prepare_quat_keys): its exact
/// slerp takes a sine, a cosine and a division per sample, thousands of instructions on a
/// Cortex-M0, where a fitted sample is a few dozen multiply-adds.
template <typename U>
[[nodiscard]] quat_fit<U> make_slerp_fit(quat<U> q1, quat<U> q2, micros t1, micros t2) noexcept;

/// The fitted curve `elapsed` µs into a segment of `span` µs (0 ≤ elapsed ≤ span), fit.valid.
template <typename U>
[[nodiscard]] quat<U> sample_quat_fit(const quat_fit<U>& fit, micros elapsed, micros span) noexcept;

/// The fitted curve on `piece` at local time u ∈ [−1, 1] (what sample_quat_fit evaluates). In
/// fixed point every multiply is round(a·b / 2^29) on 32-bit raw values (detail::mul32x32), the
/// same on every target, so the certification at load holds bit for bit on the device.
template <typename U>
[[nodiscard]] quat<U> evaluate_quat_fit(const quat_fit<U>& fit, int piece, U u) noexcept;

} // namespace kr::core
