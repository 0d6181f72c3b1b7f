// Catmull–Rom through the keys as the Barry–Goldman pyramid, with the knots at the key times:
// correct for irregular key spacing (the uniform formula assumes equal spacing and overshoots
// when it is not).
//
// For the segment [t1, t2] with neighbours (t0, p0) and (t3, p3):
//   A1 = lerp(p0, p1; t0..t1)   A2 = lerp(p1, p2; t1..t2)   A3 = lerp(p2, p3; t2..t3)
//   B1 = lerp(A1, A2; t0..t2)   B2 = lerp(A2, A3; t1..t3)
//   C  = lerp(B1, B2; t1..t2)
// where lerp(a, b; ta..tb) at t is a + (b − a)(t − ta)/(tb − ta) (extrapolating outside).
// At the ends of a track the missing neighbour is a phantom key mirrored in time and value:
// t₋₁ = 2t₀ − t₁, p₋₁ = 2p₀ − p₁ (and likewise after the last key). With two keys only, the
// curve is the straight line.
#pragma once

#include "kr/core/curves/point_ops.hpp"

namespace kr::core {

template <typename P>
[[nodiscard]] constexpr P catmull_rom_time(P p0, P p1, P p2, P p3, micros t0, micros t1, micros t2, micros t3,
                                           micros t) noexcept {
    const P a1 = lerp_time(p0, p1, t - t0, t1 - t0);
    const P a2 = lerp_time(p1, p2, t - t1, t2 - t1);
    const P a3 = lerp_time(p2, p3, t - t2, t3 - t2);
    const P b1 = lerp_time(a1, a2, t - t0, t2 - t0);
    const P b2 = lerp_time(a2, a3, t - t1, t3 - t1);
    return lerp_time(b1, b2, t - t1, t2 - t1);
}

/// The phantom neighbour before a first key p0 (or after a last key): 2·p0 − p1.
template <typename P>
[[nodiscard]] constexpr P mirror_point(P p0, P p1) noexcept {
    return p0 + (p0 - p1);
}

} // namespace kr::core
