// Division by a divisor that stays the same for many divisions (the tick's dt), without
// dividing: a Cortex-M0 divides nothing in hardware, and fixed's `/` is a 32-step
// shift-subtract loop of about 250 instructions. The divisor's reciprocal is prepared once;
// each quotient is then one 32 × 32-bit product for an estimate and one more for its remainder,
// which corrects the estimate to exactly fixed's own quotient (rounded half away from zero,
// saturated) — so a caller may swap `a / d` for `divisor.divide(a)` without changing a bit.
#pragma once

#include <cstdint>

#include "kr/core/number/fixed.hpp"
#include "kr/core/number/wide_int.hpp"

namespace kr::core {

template <typename F>
class fixed_divisor {
    static constexpr int frac = F::frac_bits;
    static_assert(frac >= 1 && frac <= 30, "the estimate's shift, 31 + ⌈log2 den⌉ − frac, must be at least 1");

public:
    constexpr fixed_divisor() noexcept = default;
    /// For den > 0.
    constexpr explicit fixed_divisor(F den) noexcept : m_den(static_cast<std::uint32_t>(den.raw())) {
        // s with 2^(s−32) < den ≤ 2^(s−31), so that R = ⌊2^s / den⌋ lies in [2^31, 2^32): the
        // estimate below is then short of the true quotient q by less than q·2^−31 + 1.
        const int bits = m_den <= 1 ? 0 : 32 - __builtin_clz(m_den - 1); // ⌈log2 den⌉
        m_shift = static_cast<std::uint8_t>(31 + bits);
        m_reciprocal = detail::udiv64_32(std::uint64_t{1} << m_shift, m_den).quotient; // 2^s < den·2^32
    }

    [[nodiscard]] constexpr F den() const noexcept { return F::from_raw(static_cast<std::int32_t>(m_den)); }

    /// a / den, the same value as fixed's division.
    [[nodiscard]] constexpr F divide(F a) const noexcept {
        const bool negative = a.raw() < 0;
        const std::uint32_t m =
            negative ? 0u - static_cast<std::uint32_t>(a.raw()) : static_cast<std::uint32_t>(a.raw());
        // ⌊m·2^frac·R / 2^s⌋ = ⌊m·R / 2^(s − frac)⌋ ≤ ⌊m·2^frac / den⌋, the shift taken on the
        // product's two words (a 64-bit shift by a variable amount is a library call on the M0).
        const std::uint64_t p = detail::umul32x32(m, m_reciprocal);
        const auto low = static_cast<std::uint32_t>(p);
        const auto high = static_cast<std::uint32_t>(p >> 32);
        const int shift = m_shift - frac; // 31 + ⌈log2 den⌉ − frac: 15 … 46 in Q16.16
        std::uint32_t q = 0;
        if (shift < 32) {
            if ((high >> shift) != 0) {
                return negative ? F::lowest() : F::max(); // the quotient is at least 2^32
            }
            q = (high << (32 - shift)) | (low >> shift);
        } else {
            q = high >> (shift - 32);
        }
        if (q >= (std::uint32_t{1} << 31)) {
            return negative ? F::lowest() : F::max(); // the true quotient is at least as large
        }
        // The remainder m·2^frac − q·den lies in [0, 2·den) (q is short by less than 2), below
        // 2^32: its value modulo 2^32 is the value, so 32-bit products and differences give it.
        std::uint32_t rest = (m << frac) - q * m_den;
        if (rest >= m_den) { // one correction at most
            ++q;
            rest -= m_den;
        }
        if (rest * 2 >= m_den) { // half away from zero (rest < den < 2^31)
            ++q;
        }
        const auto s = static_cast<std::int64_t>(q);
        return F::from_raw(detail::saturate32(negative ? -s : s));
    }

private:
    std::uint32_t m_den = 0;
    std::uint32_t m_reciprocal = 0;
    std::uint8_t m_shift = 0;
};

} // namespace kr::core
