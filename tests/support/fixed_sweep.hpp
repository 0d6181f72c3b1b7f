// Accuracy sweeps of the fixed-point functions against a higher-precision reference.
//
// The same sweep runs on the host (reference: long double, dense strides) and on the Cortex-M
// and ARM Linux targets (reference: the target's libm in double, coarser strides). The error
// is |result_raw − exact · 2^Frac| in LSB of the result, where "exact" is the reference
// function of the exact input value (inputs are exact in both reference types).
#pragma once

#include <cstdint>

#include "kr/core/number/fixed.hpp"

namespace kr::test {

struct sweep_result {
    double max_error_lsb = 0;
    std::int64_t worst_raw = 0; ///< an input where the largest error was seen (first argument)
    std::int64_t worst_raw2 = 0;
    std::uint64_t count = 0;
};

template <typename Real>
constexpr Real abs_real(Real v) {
    return v < 0 ? -v : v;
}

/// Runs f over raw inputs lo, lo + stride, … ≤ hi and compares with ref (in Real).
template <int Frac, typename Real, typename F, typename Ref>
sweep_result sweep_unary(std::int64_t lo, std::int64_t hi, std::int64_t stride, F f, Ref ref) {
    using fx = kr::core::fixed<Frac>;
    const Real scale = static_cast<Real>(fx::one_raw);
    sweep_result out;
    for (std::int64_t raw = lo; raw <= hi; raw += stride) {
        const fx x = fx::from_raw(static_cast<std::int32_t>(raw));
        const Real exact = ref(static_cast<Real>(raw) / scale) * scale;
        const Real err = abs_real(static_cast<Real>(f(x).raw()) - exact);
        if (err > out.max_error_lsb) {
            out.max_error_lsb = static_cast<double>(err);
            out.worst_raw = raw;
        }
        ++out.count;
    }
    return out;
}

/// Runs f(y, x) over n pseudo-random raw pairs (from `next`, returning int32) and a ring of
/// points at every magnitude, against ref.
template <int Frac, typename Real, typename Rng, typename F, typename Ref>
sweep_result sweep_binary(Rng& rng, std::uint64_t n, F f, Ref ref) {
    using fx = kr::core::fixed<Frac>;
    const Real scale = static_cast<Real>(fx::one_raw);
    sweep_result out;
    auto check = [&](std::int32_t ry, std::int32_t rx) {
        const Real exact = ref(static_cast<Real>(ry) / scale, static_cast<Real>(rx) / scale) * scale;
        const Real err = abs_real(static_cast<Real>(f(fx::from_raw(ry), fx::from_raw(rx)).raw()) - exact);
        if (err > out.max_error_lsb) {
            out.max_error_lsb = static_cast<double>(err);
            out.worst_raw = ry;
            out.worst_raw2 = rx;
        }
        ++out.count;
    };
    for (std::uint64_t i = 0; i < n; ++i) {
        // Random magnitudes as well as random values: shift by 0..31 bits.
        const std::uint64_t bits = rng.next_u64();
        const int shift_y = static_cast<int>(bits & 31u);
        const int shift_x = static_cast<int>((bits >> 5) & 31u);
        check(rng.next_i32() >> shift_y, rng.next_i32() >> shift_x);
    }
    // Axes, diagonals and their neighbours, where octant logic changes branch.
    const std::int32_t mags[] = {1, 2, 3, 1000, 65536, 1 << 20, INT32_MAX};
    for (std::int32_t m : mags) {
        const std::int32_t pts[][2] = {{0, m},  {m, 0},   {0, -m},    {-m, 0},    {m, m},        {-m, m},
                                       {m, -m}, {-m, -m}, {m, m - 1}, {m - 1, m}, {-m, -(m - 1)}};
        for (const auto& p : pts) {
            check(p[0], p[1]);
        }
    }
    return out;
}

} // namespace kr::test
