// Bézier curves.
//
// 1. Cubic Bézier TIME curves (animator handles). Between keys (t0, v0) and (t1, v1), the key's
//    out handle (dt ≥ 0, dv) and the next key's in handle (dt ≤ 0, dv), relative to their keys,
//    give the control points P0 = (t0, v0), P1 = P0 + out, P2 = (t1, v1) + in, P3 = (t1, v1).
//    The curve is a function of time: x(u) = t is solved for u, then y(u) is the value, with
//        B(u) = (1−u)³ P0 + 3(1−u)²u P1 + 3(1−u)u² P2 + u³ P3.
//    A handle longer in time than the segment is scaled toward its key to the segment's length
//    (each handle on its own, as Blender's F-curves do), which keeps x(u) monotonic.
// 2. Degree-n Bézier over a run of control points (the `bezier_n` channel): de Casteljau.
#pragma once

#include <cstdint>

#include "kr/core/curves/point_ops.hpp"

namespace kr::core {

/// What floating point precomputes per segment for a fast solve: the power form, and — when the
/// owner of the keys gives it a table — the inverse u(s) of x(u) on 64 equal pieces of s, each as
/// the degree-4 polynomial through the exact u at the piece's Chebyshev nodes. A sample
/// evaluates its piece's polynomial (mostly within 1e-10 of the root) and takes one Newton step,
/// whose slope is the polynomial's own (no division). The step is certain to finish the solve
/// when the guess is within 1e-9 of s in x (1e-6 in float), x′ > 0.05 and the slopes agree: on
/// a certified piece, whose probes show that with a margin, the sample goes unchecked; on the
/// others it is checked, and a sample that fails — pieces where x′ < 0.05 (a handle with no
/// time length makes the inverse vertical) — is solved the careful way (Newton safeguarded by
/// bisection), as is every sample of a segment without a table. Fixed point carries none of
/// this: it uses the Bernstein form, whose terms stay within Q3.29's range.
///
/// A table costs 2.5 KiB in double (1.25 KiB in float), so it lives apart from the segment, in
/// an array the loader sizes to the Bézier segments it has (and bounds: a show of a million
/// Bézier keys keeps tables for the first ones only). Builds for small microcontrollers define
/// KR_CORE_COMPACT (the bare-metal CMake does) and have no tables: the segment is its power form.
#if defined(KR_CORE_COMPACT) && KR_CORE_COMPACT
inline constexpr int bezier_inverse_pieces = 0;
#else
inline constexpr int bezier_inverse_pieces = 64;
#endif

/// The inverse table of one floating-point segment (see bezier_fast_form).
template <typename U>
struct bezier_inverse_table {
    static constexpr int pieces = bezier_inverse_pieces;
    static constexpr int degree = 4;
    /// u ≈ Σ c_i r^i, r = 64 s − k on piece k
    U coef[pieces > 0 ? pieces : 1][degree + 1]{};
    std::uint64_t checked_pieces = 0; ///< bit k: piece k is not certified (its samples are checked)
};

template <typename V, bool = is_fixed_v<V>>
struct bezier_fast_form {
    unit_t<V> ax{}, bx{}, cx{}; ///< x(u) = ((ax u + bx) u + cx) u
    unit_t<V> ax3{}, bx2{};     ///< 3 ax, 2 bx: x′(u) = (ax3 u + bx2) u + cx
    V ay{}, by{}, cy{};         ///< y(u) = y0 + ((ay u + by) u + cy) u
    V ay3{}, by2{};             ///< 3 ay, 2 by: y′(u) = (ay3 u + by2) u + cy
    /// The segment's inverse table, or none (every sample solved the careful way).
    const bezier_inverse_table<unit_t<V>>* inverse = nullptr;
};
template <typename V>
struct bezier_fast_form<V, true> {};

/// A cubic time curve normalised to the segment: x0 = 0, x3 = 1, x1, x2 ∈ [0, 1]; y in values.
template <typename V>
struct bezier_segment {
    unit_t<V> x1{};
    unit_t<V> x2{};
    V y0{};
    V y1{};
    V y2{};
    V y3{};
    [[no_unique_address]] bezier_fast_form<V> fast{};
};

/// Whether segments of V take an inverse table (floating point, outside compact builds).
template <typename V>
inline constexpr bool bezier_has_tables = !is_fixed_v<V> && bezier_inverse_pieces > 0;

/// Builds the normalised segment, shortening handles that overreach (Blender's rule).
/// Preconditions (validated by loaders): t1 > t0, out_dt ≥ 0, in_dt ≤ 0.
template <typename V>
[[nodiscard]] bezier_segment<V> make_bezier_segment(micros t0, V v0, micros out_dt, V out_dv, micros t1, V v1,
                                                    micros in_dt, V in_dv) noexcept;

/// Fills `table` for `seg` (floating point; a no-op where bezier_has_tables is false) and points
/// the segment at it. The table must outlive every copy of the segment.
template <typename V>
void attach_bezier_inverse(bezier_segment<V>& seg, bezier_inverse_table<unit_t<V>>& table) noexcept;

/// u ∈ [0, 1] with x(u) = s (s clamped to [0, 1]): Newton steps safeguarded by bisection on a
/// bracket, so flat spots (x′(u) = 0, e.g. zero-length handles) and double roots cannot
/// diverge or produce NaN; s = 0 and s = 1 give exactly 0 and 1.
template <typename V>
[[nodiscard]] unit_t<V> solve_bezier_u(const bezier_segment<V>& seg, unit_t<V> s) noexcept;

/// y(u).
template <typename V>
[[nodiscard]] V bezier_y(const bezier_segment<V>& seg, unit_t<V> u) noexcept;

/// The value at normalised time s: exactly y0 at s ≤ 0 and y3 at s ≥ 1.
template <typename V>
[[nodiscard]] V sample_bezier(const bezier_segment<V>& seg, unit_t<V> s) noexcept;

/// The most control points a bezier_n curve may have (de Casteljau works in a stack buffer).
inline constexpr int max_bezier_n = 64;

/// The degree-(count−1) Bézier of `count` points at s ∈ [0, 1], by de Casteljau (stable for any
/// degree: only convex combinations). count must be in [1, max_bezier_n]. `get(i)` returns point i.
template <typename P, typename U, typename Get>
[[nodiscard]] constexpr P de_casteljau(int count, U s, Get get) noexcept {
    P work[max_bezier_n];
    const int n = count < max_bezier_n ? count : max_bezier_n;
    for (int i = 0; i < n; ++i) {
        work[i] = get(i);
    }
    for (int level = n - 1; level > 0; --level) {
        for (int i = 0; i < level; ++i) {
            work[i] = lerp(work[i], work[i + 1], s);
        }
    }
    return work[0];
}

} // namespace kr::core
