// Interpolating rotations: SLERP, normalised lerp, and quaternion Catmull–Rom.
//
// slerp(a, b; s) = (sin((1 − s)Ω)·a + sin(sΩ)·b) / sin Ω, the constant-speed great arc, with:
//   - shortest path: b is negated when a·b < 0 (q and −q are the same rotation, but the arc to
//     −q is the long way round);
//   - Ω = 2·atan2(|a − b|, |a + b|) instead of acos(a·b): no clamp needed, and accurate for
//     small and near-π angles where acos loses half the digits;
//   - small angles (Ω < 1e-3) fall back to nlerp, which agrees to O(Ω³), instead of 0/0;
//   - any s is allowed (extrapolation), which the Catmull–Rom pyramid needs.
// Inputs are unit quaternions; results are unit to rounding.
#pragma once

#include "kr/core/geometry/quat.hpp"
#include "kr/core/number/numeric.hpp"

namespace kr::core {

template <typename U>
[[nodiscard]] quat<U> slerp(quat<U> a, quat<U> b, U s) noexcept;

/// normalised((1 − s)·a + s·b'), b' = ±b on a's hemisphere. Cheaper; not constant speed.
template <typename U>
[[nodiscard]] quat<U> nlerp(quat<U> a, quat<U> b, U s) noexcept;

/// A slerp segment with its arc precomputed once (what tracks store per key), so that sampling
/// costs one sin/cos pair and no inverse trigonometry.
template <typename U>
struct slerp_arc {
    U omega{};         ///< Ω, radians in [0, π]
    U sin_omega{};     ///< sin Ω
    U cos_omega{};     ///< cos Ω = |a·b|
    bool flip = false; ///< b is used as −b (shortest path)
};

template <typename U>
[[nodiscard]] slerp_arc<U> make_slerp_arc(quat<U> a, quat<U> b) noexcept;

/// Same result as slerp(a, b, s), using the precomputed arc.
template <typename U>
[[nodiscard]] quat<U> slerp(quat<U> a, quat<U> b, const slerp_arc<U>& arc, U s) noexcept;

/// slerp(a, b; num/den), extrapolating outside [0, 1] (den > 0). In fixed point a ratio
/// beyond ±1.9 (the Catmull–Rom pyramid across a much shorter neighbouring segment) is taken as
/// a·(a⁻¹b)^s with the power's angle in Q6.25, since s itself may not fit Q3.29; ratios up to
/// about ±40 are exact to rounding.
template <typename U>
[[nodiscard]] quat<U> slerp_time(quat<U> a, quat<U> b, micros num, micros den) noexcept;

/// Quaternion Catmull–Rom: the Barry–Goldman pyramid of catmull_rom.hpp with slerp_time in
/// place of lerp_time, knots at the key times. Evaluates the segment [t1, t2] at t.
template <typename U>
[[nodiscard]] quat<U> quat_catmull_rom(quat<U> q0, quat<U> q1, quat<U> q2, quat<U> q3, micros t0, micros t1, micros t2,
                                       micros t3, micros t) noexcept;

/// The phantom key beyond an end key q0 with neighbour q1: q0 rotated on past q0 by the same
/// arc, slerp(q1, q0; 2).
template <typename U>
[[nodiscard]] quat<U> mirror_rotation(quat<U> q0, quat<U> q1) noexcept {
    return slerp(q1, q0, U(2));
}

} // namespace kr::core
