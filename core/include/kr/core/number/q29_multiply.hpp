// The multiply of the certified fits (quat_fit.hpp, scalar_fit.hpp): a·b / 2^29 for raw Q3.29
// values in 32-bit arithmetic only, the same on every target — the fits are certified at load
// with this very arithmetic, so what was checked there is what the device computes.
#pragma once

#include <cstdint>

namespace kr::core::detail {

/// A raw Q3.29 value split for mul_q29: its high half (arithmetic) and its low 16 bits.
struct q29_halves {
    std::int32_t hi; ///< a >> 16 (arithmetic)
    std::int32_t lo; ///< a & 0xFFFF
};
[[gnu::always_inline]] inline q29_halves halves(std::int32_t a) { return {a >> 16, a & 0xFFFF}; }

/// a·b / 2^29: three 16-bit partial products (one instruction each on a Cortex-M0, which has no
/// 32 × 32 → 64 multiply). The low × low one is left out: it is below 2^32, so it adds less than
/// 8 LSB (2^−29 each) to the product, and each Horner step of a fit is certified with this very
/// arithmetic. Within 10 LSB below the exact product. Valid while the product is inside ±4,
/// which the fits' coefficients guarantee where they are made.
[[gnu::always_inline]] inline std::int32_t mul_q29(q29_halves a, q29_halves b) {
    const auto hh = static_cast<std::uint32_t>(a.hi * b.hi) << 3; // · 2^32 / 2^29
    const std::int32_t mid = ((a.hi * b.lo) >> 13) + ((a.lo * b.hi) >> 13);
    return static_cast<std::int32_t>(hh + static_cast<std::uint32_t>(mid));
}
[[gnu::always_inline]] inline std::int32_t mul_q29(std::int32_t a, std::int32_t b) {
    return mul_q29(halves(a), halves(b));
}

} // namespace kr::core::detail
