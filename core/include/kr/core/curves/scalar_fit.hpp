// Scalar segments at the cost of a few multiply-adds on a microcontroller without an FPU. A
// fixed-point Bézier segment solves x(u) = t per sample, an easing evaluates its curve (sine,
// powers, square roots, 2^x) and a Catmull–Rom segment runs the Barry–Goldman pyramid: each
// costs thousands of instructions on a Cortex-M0. Instead, each such segment is fitted once,
// when the keys are prepared (fit_scalar_keys in keys.hpp), by one cubic where that certifies
// (the curve is a cubic in time), else by quintics in time on pieces —
// interpolating the exact curve, computed in double, at Chebyshev nodes — and each piece is
// CERTIFIED: evaluated exactly as the sampler will, in its integer arithmetic, at 8·(degree +
// 1) + 1 evenly spaced microseconds and compared with the exact curve. A piece that fails is
// halved, down to 1/32 of the segment; a finest piece that still fails leaves its cell to the
// exact path, as every sample of a segment without a fit takes it. Then the whole fit is
// checked again at 33 points of every cell. docs/math.md ("Scalar segments, fitted") has the
// bound.
//
// A sample of a fitted piece: its time ratio by one prepared multiply (no division), Horner in
// the piece's local time u ∈ [−1, 1] with Q3.29 partial products, and a shift, as the fit's
// to scale the normalised curve p(u) to values: v = v_key + 2^r·p(u) is a shift.
//
// Floating point keeps no fits: its exact paths are quick where it runs (a PC, the M4F's FPU).
#pragma once

#include <cstdint>

#include "kr/core/number/numeric.hpp"
#include "kr/core/number/q29_multiply.hpp"

namespace kr::core {

template <typename V>
struct scalar_fit_traits {
    static constexpr bool enabled = false;
};
template <>
struct scalar_fit_traits<q16_16> {
    static constexpr bool enabled = true;
    static constexpr int degree = 5;
    static constexpr int max_piece_bits = 5; ///< pieces down to 1/32 of a segment
    /// Certified error: the smaller of `tolerance` of the segment's value extent (at least 1)
    /// and tolerance_absolute + tolerance_of_change·|v_next − v_key| — half the bounds the
    /// tests hold fixed point to (2e-5 of a curve's range; 1e-3 + 3e-5 of a key's change).
    static constexpr double tolerance = 1e-5;
    static constexpr double tolerance_absolute = 5e-4;
    static constexpr double tolerance_of_change = 1.5e-5;
};

/// One piece's normalised curve p(u) = Σ c[k]·u^k, u ∈ [−1, 1], raw Q3.29, on a dyadic part
/// of the segment: 2^−level of it.
struct scalar_fit_piece {
    static constexpr int degree = scalar_fit_traits<q16_16>::degree;
    std::int32_t c[degree + 1];
    std::uint8_t level;
};

/// One segment's fit: its time cut into 2^max_piece_bits equal cells, each cell covered by one
/// piece (a piece covers 2^(max_piece_bits − level) neighbouring cells: pieces are finer only
/// where the curve needs it) or by none — the cells whose piece did not certify at the finest
/// level, whose samples take the exact path. The pieces live apart, in an array the owner of
/// the keys sizes.
template <typename V>
struct scalar_fit {
    static constexpr int cell_bits = scalar_fit_traits<q16_16>::max_piece_bits;
    static constexpr std::uint8_t exact_cell = 0xFF;
    const scalar_fit_piece* pieces = nullptr;
    /// elapsed/span in Q31 is the high word of (elapsed << ratio_shift)·ratio_scale.
    std::uint32_t ratio_scale = 0;
    std::uint8_t ratio_shift = 0;
    /// What p = 1 is worth, as a power of two: 2^(29 − reach_shift) raw Q16.16 (at least the
    /// curve's largest distance from the key's value), so v = v_key + round(p / 2^reach_shift)
    /// takes a shift, not a product. −3 ≤ reach_shift ≤ 29.
    std::int8_t reach_shift = 0;
    /// The piece of each cell (an index into pieces), or exact_cell.
    std::uint8_t cell_piece[1 << cell_bits]{};
    /// The pieces' degree: 5, or 3 (their higher coefficients 0) where one cubic covers the
    /// segment — the curve is a cubic in time — and a sample takes two Horner steps fewer.
    std::uint8_t degree = scalar_fit_piece::degree;
};

/// A key's link to its segment's fit: a pointer where V has fits, nothing otherwise (so a
/// floating-point key keeps its size).
template <typename V, bool = scalar_fit_traits<V>::enabled>
struct scalar_fit_link {
    const scalar_fit<V>* fit = nullptr;
};
template <typename V>
struct scalar_fit_link<V, false> {};

/// Where fit_scalar_keys puts the fits and their pieces, and how much of it is used.
template <typename V>
struct scalar_fit_pool {
    scalar_fit<V>* fits = nullptr;
    unsigned fit_capacity = 0;
    scalar_fit_piece* pieces = nullptr;
    unsigned piece_capacity = 0;
    unsigned fits_used = 0;
    unsigned pieces_used = 0;
};

/// The most pieces one segment's fit can take from a pool.
inline constexpr unsigned scalar_fit_max_pieces = 1u << scalar_fit_traits<q16_16>::max_piece_bits;

/// elapsed/span in Q31 (below 2^31 for elapsed < span): the cell is its top cell_bits bits.
/// The high word of the 64-bit product from three 16-bit partial products (the low × low one
/// only carries into it): within 2 LSB below the exact one, i.e. 2^−30 of the span.
[[gnu::always_inline]] inline std::uint32_t scalar_fit_ratio(const scalar_fit<q16_16>& fit,
                                                             std::uint32_t elapsed) noexcept {
    const std::uint32_t a = elapsed << fit.ratio_shift, b = fit.ratio_scale;
    const std::uint32_t ah = a >> 16, al = a & 0xFFFFu, bh = b >> 16, bl = b & 0xFFFFu;
    return ah * bh + ((ah * bl) >> 16) + ((al * bh) >> 16);
}

/// sample_scalar_fit from the time ratio x = scalar_fit_ratio(fit, elapsed) (the components of
/// a vec3 segment share their span, so they share x).
[[gnu::always_inline]] inline bool sample_scalar_fit_at(const scalar_fit<q16_16>& fit, std::int32_t v_raw,
                                                        std::uint32_t x, std::int32_t& out) noexcept {
    const std::uint8_t index = fit.cell_piece[x >> (31 - scalar_fit<q16_16>::cell_bits)];
    if (index == scalar_fit<q16_16>::exact_cell) {
        return false;
    }
    const scalar_fit_piece& piece = fit.pieces[index];
    // The local time on the piece: the bits of x below its own 2^−level of the segment.
    const std::int32_t u = static_cast<std::int32_t>(((x << piece.level) & 0x7FFFFFFFu) >> 1) - (1 << 29);
    const std::int32_t* c = piece.c;
    const detail::q29_halves uh = detail::halves(u);
    std::int32_t p = 0;
    if (fit.degree == 3) {
        p = c[3];
#pragma GCC unroll 4
        for (int k = 2; k >= 0; --k) {
            p = detail::mul_q29(detail::halves(p), uh) + c[k];
        }
    } else {
        p = c[scalar_fit_piece::degree];
#pragma GCC unroll 8
        for (int k = scalar_fit_piece::degree - 1; k >= 0; --k) {
            p = detail::mul_q29(detail::halves(p), uh) + c[k];
        }
    }
    // reach = 2^(29 − reach_shift): the value is v + p / 2^reach_shift, rounded.
    const int shift = fit.reach_shift;
    if (shift > 0) {
        // |p| < 2^31 − 2^28 (Horner stays within ±3.5): the rounding term cannot overflow, and
        // the sum cannot either — the fit took only pieces where |v| + |p|/2^shift stays inside
        // 32 bits (scalar_fit.cpp: fits_in_32_bits).
        out = v_raw + ((p + (std::int32_t{1} << (shift - 1))) >> shift);
    } else {
        out = detail::add_wide(v_raw, static_cast<std::int64_t>(p) * (std::int64_t{1} << -shift)); // p may be < 0
    }
    return true;
}

/// The fitted value `elapsed` µs into the segment (0 < elapsed < span) from the key's value
/// v_raw, into `out` (raw); false if that piece is not certified (take the exact path).
[[gnu::always_inline]] inline bool sample_scalar_fit(const scalar_fit<q16_16>& fit, std::int32_t v_raw,
                                                     std::uint32_t elapsed, std::int32_t& out) noexcept {
    return sample_scalar_fit_at(fit, v_raw, scalar_fit_ratio(fit, elapsed), out);
}

} // namespace kr::core
