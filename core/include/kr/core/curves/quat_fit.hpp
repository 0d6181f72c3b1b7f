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
/// Fixed point also keeps the segment's time ratio as a multiply, as a scalar fit does
/// (scalar_fit.hpp): elapsed/span in Q31 — which is pieces·elapsed/span in Q29 for the 4 pieces
/// — is the high word of (elapsed << ratio_shift)·ratio_scale from three 16-bit partial
/// products, within 2^−30 of the span below the exact ratio, with no 64-bit product, shift or
/// division per sample (ratio_scale 0: a span of 2^31 µs or more, divided instead).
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
/// fixed point every multiply is detail::mul_q29 on 32-bit raw values, the same on every
/// target, so the certification at load holds bit for bit on the device.
template <typename U>
[[nodiscard]] quat<U> evaluate_quat_fit(const quat_fit<U>& fit, int piece, U u) noexcept;

/// The fitted curve `elapsed` µs into its segment (0 ≤ elapsed ≤ span), for a fixed-point fit
/// with a prepared ratio (ratio_scale ≠ 0): what sample_quat_fit computes there, bit for bit,
/// from 32-bit time. Inline, so the fast path (clip.cpp) takes one call, not two.
[[nodiscard]] inline quat<q3_29> sample_quat_fit_prepared(const quat_fit<q3_29>& fit, std::uint32_t elapsed) noexcept {
    // x = elapsed/span in Q31 = pieces·elapsed/span in Q29 (4 pieces): the piece is its top two
    // bits, u = 2·frac − 1. Three 16-bit partial products, as scalar_fit_ratio takes them.
    static_assert(quat_fit<q3_29>::pieces == 4);
    const std::uint32_t a = elapsed << fit.ratio_shift, b = fit.ratio_scale;
    const std::uint32_t ah = a >> 16, al = a & 0xFFFFu, bh = b >> 16, bl = b & 0xFFFFu;
    const std::uint32_t x = ah * bh + ((ah * bl) >> 16) + ((al * bh) >> 16);         // ≤ 2^31 (elapsed ≤ span)
    const int piece = static_cast<int>(x >> 29) < 4 ? static_cast<int>(x >> 29) : 3; // elapsed = span: u = 1
    const std::uint32_t frac = x - (static_cast<std::uint32_t>(piece) << 29);
    return evaluate_quat_fit(fit, piece, q3_29::from_raw(static_cast<std::int32_t>(frac << 1) - q3_29::one_raw));
}

} // namespace kr::core
