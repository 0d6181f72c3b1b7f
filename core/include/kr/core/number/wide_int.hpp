// Integer helpers for the fixed-point core that stay within what a Cortex-M0 does cheaply.
//
// Conventions: every routine here is exact or states its rounding. Nothing here divides a 64-bit
// value with the compiler's '/' operator: on ARMv6-M/ARMv7-M that becomes a call to
// __aeabi_uldivmod (hundreds of cycles, and a symbol the Cortex-M tests forbid). The
// shift-subtract loops below use only 32-bit registers and a fixed 32 iterations instead.
#pragma once

#include <cstdint>
#include <type_traits>

namespace kr::core::detail {

/// a·b, 32 × 32 → 64 bits unsigned. ARMv6-M multiplies 32 × 32 → 32 only, and the compiler's
/// 64-bit product is a call to __aeabi_lmul (a full 64 × 64 product): four 16-bit partial
/// products instead, exact, with no call.
[[gnu::always_inline]] constexpr std::uint64_t umul32x32(std::uint32_t a, std::uint32_t b) noexcept {
#if defined(__ARM_ARCH_6M__)
    const std::uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    const std::uint32_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
    const std::uint32_t mid = lh + hl;
    const std::uint32_t mid_carry = mid < lh ? 0x10000u : 0u; // lh + hl overflowed: 2^48
    const std::uint32_t lo = ll + (mid << 16);
    const std::uint32_t hi = hh + (mid >> 16) + mid_carry + (lo < ll ? 1u : 0u);
    return (std::uint64_t{hi} << 32) | lo;
#else
    return std::uint64_t{a} * b;
#endif
}

/// round(a·b / 2³²) (ties up): the high word of the product, rounded by the low word's top
/// bit. On ARMv6-M the four 16-bit partial products are summed so that no sum can carry out of
/// 32 bits (lh + ⌊ll/2¹⁶⌋ and hl + that sum's low half are both below 2³²), so no carry tests
/// are needed: about half the instructions of the full product.
[[gnu::always_inline]] constexpr std::uint32_t umul32x32_high_rounded(std::uint32_t a, std::uint32_t b) noexcept {
#if defined(__ARM_ARCH_6M__)
    const std::uint32_t al = a & 0xFFFFu, ah = a >> 16, bl = b & 0xFFFFu, bh = b >> 16;
    const std::uint32_t t = al * bh + ((al * bl) >> 16);
    const std::uint32_t u = ah * bl + (t & 0xFFFFu);
    // The low word is (u mod 2¹⁶)·2¹⁶ + (ll mod 2¹⁶): its top bit is u's bit 15.
    return ah * bh + (t >> 16) + (u >> 16) + ((u >> 15) & 1u);
#else
    return static_cast<std::uint32_t>((std::uint64_t{a} * b + (std::uint64_t{1} << 31)) >> 32);
#endif
}

/// v + ⌊(x·s + 2³¹) / 2³²⌋ — v plus the signed product x·s (x unsigned, s signed) divided by 2³²,
/// rounded half up — modulo 2³², as the caller proves no overflow (keys.hpp: fixed_line_at).
/// The signed product's high word is the unsigned one less x where s < 0 (two's complement).
[[gnu::always_inline]] constexpr std::int32_t add_mul_high_rounded(std::int32_t v, std::uint32_t x,
                                                                   std::int32_t s) noexcept {
#if defined(__ARM_ARCH_6M__)
    if (!std::is_constant_evaluated()) {
        // umul32x32_high_rounded's sums and the sign's correction in 21 instructions and six
        // registers: the compiler's version spills three on the M0, in the loop every linear
        // sample takes. u's bit 15 (the rounding bit) is what the shift of u by 16 leaves in the
        // carry flag.
        auto vv = static_cast<std::uint32_t>(v), b = static_cast<std::uint32_t>(s);
        std::uint32_t al = 0, bl = 0, t = 0;
        asm(".syntax unified\n\t" // GCC hands Thumb-1 inline assembly over in divided syntax
            "asrs %[t], %[b], #31\n\t"
            "ands %[t], %[a]\n\t"
            "subs %[v], %[v], %[t]\n\t" // v −= (s < 0 ? x : 0)
            "uxth %[al], %[a]\n\t"
            "lsrs %[a], %[a], #16\n\t" // a = ah
            "uxth %[bl], %[b]\n\t"
            "lsrs %[b], %[b], #16\n\t" // b = bh
            "movs %[t], %[al]\n\t"
            "muls %[t], %[bl]\n\t" // al·bl
            "lsrs %[t], %[t], #16\n\t"
            "muls %[al], %[b]\n\t"       // al·bh
            "adds %[t], %[t], %[al]\n\t" // t = al·bh + ⌊al·bl / 2¹⁶⌋
            "muls %[bl], %[a]\n\t"       // ah·bl
            "uxth %[al], %[t]\n\t"
            "adds %[bl], %[bl], %[al]\n\t" // u = ah·bl + (t mod 2¹⁶)
            "lsrs %[t], %[t], #16\n\t"
            "muls %[b], %[a]\n\t" // ah·bh
            "adds %[b], %[b], %[t]\n\t"
            "lsrs %[al], %[bl], #16\n\t" // carry: u's bit 15
            "adcs %[b], %[al]\n\t"       // the rounded high word
            "adds %[v], %[v], %[b]"
            : [v] "+l"(vv), [a] "+l"(x), [b] "+l"(b), [al] "=&l"(al), [bl] "=&l"(bl), [t] "=&l"(t)
            :
            : "cc");
        return static_cast<std::int32_t>(vv);
    }
#endif
    std::uint32_t high = umul32x32_high_rounded(x, static_cast<std::uint32_t>(s));
    high -= s < 0 ? x : 0u;
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(v) + high);
}

/// a·b, 32 × 32 → 64 bits signed (two's complement correction of the unsigned product).
constexpr std::int64_t mul32x32(std::int32_t a, std::int32_t b) noexcept {
#if defined(__ARM_ARCH_6M__)
    const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
    const std::uint64_t p = umul32x32(ua, ub);
    std::uint32_t hi = static_cast<std::uint32_t>(p >> 32);
    hi -= a < 0 ? ub : 0u;
    hi -= b < 0 ? ua : 0u;
    return static_cast<std::int64_t>((std::uint64_t{hi} << 32) | static_cast<std::uint32_t>(p));
#else
    return std::int64_t{a} * b;
#endif
}

/// d·s exactly for a wide d (|d| < 2^32: the difference of two 32-bit values) and a 32-bit s.
/// A d that fits 32 bits (nearly always) takes mul32x32's four 16-bit products on the M0, not
/// the compiler's 64 × 64-bit product call.
constexpr std::int64_t mul_wide32(std::int64_t d, std::int32_t s) noexcept {
#if defined(__ARM_ARCH_6M__)
    if (d >= INT32_MIN && d <= INT32_MAX) {
        return mul32x32(static_cast<std::int32_t>(d), s);
    }
#endif
    return d * s;
}

/// Quotient and remainder of a 64-by-32-bit unsigned division.
struct udiv_result {
    std::uint32_t quotient;
    std::uint32_t remainder;
    bool overflow; ///< true when the quotient does not fit 32 bits (or the divisor is 0)
};

#if defined(__thumb__)
/// The 32 steps of udiv64_32's restoring division for hi < d, in Thumb assembly
/// (wide_int.cpp): the 64-bit remainder shifts left through the carry flag and the quotient's
/// bits enter `lo` as the dividend's leave it, about 6 instructions a step against the C loop's
/// 14 on a Cortex-M0 (which divides nothing in hardware). Same quotient and remainder.
udiv_result udiv64_32_steps(std::uint32_t hi, std::uint32_t lo, std::uint32_t d) noexcept;
#endif

/// n / d for n < d·2^32, by restoring division on 32-bit words (32 fixed iterations).
/// Returns overflow = true, quotient = UINT32_MAX when the quotient needs more than 32 bits.
constexpr udiv_result udiv64_32(std::uint64_t n, std::uint32_t d) noexcept {
    std::uint32_t hi = static_cast<std::uint32_t>(n >> 32);
    if (d == 0 || hi >= d) {
        return {UINT32_MAX, 0, true};
    }
#if defined(__x86_64__) || defined(__aarch64__)
    // 64-bit CPUs divide 64 by 64 bits in hardware: the same exact quotient, many times faster.
    return {static_cast<std::uint32_t>(n / d), static_cast<std::uint32_t>(n % d), false};
#else
    std::uint32_t lo = static_cast<std::uint32_t>(n);
#if defined(__thumb__)
    if (!std::is_constant_evaluated()) {
        return udiv64_32_steps(hi, lo, d);
    }
#endif
    std::uint32_t q = 0;
    for (int i = 0; i < 32; ++i) {
        // Shift the 64-bit partial remainder (hi:lo) left by one; hi < d holds before the shift,
        // so the bit shifted out of hi decides whether (hi:lo) >= d even when hi wrapped.
        const std::uint32_t carry = hi >> 31;
        hi = (hi << 1) | (lo >> 31);
        lo <<= 1;
        q <<= 1;
        if (carry != 0 || hi >= d) {
            hi -= d;
            q |= 1u;
        }
    }
    return {q, hi, false};
#endif
}

/// floor(sqrt(n)) and the remainder n − floor(sqrt(n))², digit by digit (no division, no tables).
struct isqrt_result {
    std::uint32_t root;
    std::uint64_t remainder;
};

/// isqrt64 for a 32-bit n, in 32-bit registers (a Cortex-M0 pays for every 64-bit shift and
/// compare of the general loop).
constexpr isqrt_result isqrt32(std::uint32_t n) noexcept {
    std::uint32_t rem = n;
    std::uint32_t root = 0;
    std::uint32_t bit = std::uint32_t{1} << 30;
    while (bit > rem) {
        bit >>= 2;
    }
    while (bit != 0) {
        if (rem >= root + bit) {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    return {root, rem};
}

constexpr isqrt_result isqrt64(std::uint64_t n) noexcept {
    if ((n >> 32) == 0) {
        return isqrt32(static_cast<std::uint32_t>(n));
    }
    // Above 2^32 the digit loop takes 32 steps of 64-bit shifts and compares (over a thousand
    // instructions on a Cortex-M0). Instead: n·4^k with bit 62 or 63 set gives a 16-bit root
    // of its top word, and from there (x ≥ √n, within 2^−15 of it) one integer Newton step,
    // ⌊(x + ⌊n/x⌋)/2⌋, lands at most a few above ⌊√n⌋ — it never goes below it from above —
    // and a few products step it down to the exact root.
    int k = 0;
    std::uint64_t m = n;
    while ((m >> 62) == 0) { // k ≤ 15: n ≥ 2^32
        m <<= 2;
        ++k;
    }
    const std::uint32_t top = isqrt32(static_cast<std::uint32_t>(m >> 32)).root; // in [2^15, 2^16)
    std::uint64_t x = (std::uint64_t{top} + 1) << (16 - k);                      // ≥ √n
    x = x > 0xFFFFFFFFu ? 0xFFFFFFFFu : x;
    const udiv_result q = udiv64_32(n, static_cast<std::uint32_t>(x)); // n/x ≤ √n < 2^32: no overflow
    auto root = static_cast<std::uint32_t>((x + q.quotient) >> 1);
    while (umul32x32(root, root) > n) {
        --root;
    }
    return {root, n - umul32x32(root, root)};
}

/// sqrt(n) rounded to the nearest integer (exact: a tie is impossible for integer n).
constexpr std::uint32_t isqrt64_rounded(std::uint64_t n) noexcept {
    const isqrt_result r = isqrt64(n);
    // n >= (root + 1/2)^2  <=>  n - root^2 >= root + 1/4  <=>  remainder > root (integers)
    return r.remainder > r.root ? r.root + 1 : r.root;
}

/// Arithmetic shift right of a signed 64-bit value with round-half-up (toward +infinity).
constexpr std::int64_t shift_round(std::int64_t v, int shift) noexcept {
    if (shift <= 0) {
        return v * (std::int64_t{1} << -shift);
    }
    return (v + (std::int64_t{1} << (shift - 1))) >> shift;
}

/// round(a·b / 2³²), ties away from zero, saturated to int64: a 64×64-bit product through
/// four 32×32 partial products (Cortex-M has no wider multiply), for Q32.32 slopes applied to
/// 64-bit device values.
constexpr std::int64_t mul_q32_round(std::int64_t a, std::int64_t b) noexcept {
    const bool negative = (a < 0) != (b < 0);
    const std::uint64_t ua = a < 0 ? 0 - static_cast<std::uint64_t>(a) : static_cast<std::uint64_t>(a);
    const std::uint64_t ub = b < 0 ? 0 - static_cast<std::uint64_t>(b) : static_cast<std::uint64_t>(b);
    const auto a0 = static_cast<std::uint32_t>(ua), a1 = static_cast<std::uint32_t>(ua >> 32);
    const auto b0 = static_cast<std::uint32_t>(ub), b1 = static_cast<std::uint32_t>(ub >> 32);
    // A 32-bit a (a channel value's distance, every tick of every output) has no a1 products:
    // skipping them halves the multiplies a Cortex-M0 does in software.
    const std::uint64_t p00 = umul32x32(a0, b0), p01 = b1 == 0 ? 0 : umul32x32(a0, b1);
    const std::uint64_t p10 = a1 == 0 ? 0 : umul32x32(a1, b0), p11 = a1 == 0 || b1 == 0 ? 0 : umul32x32(a1, b1);
    // Bits 32…63 of the product, with their carries into bit 64 and up.
    const std::uint64_t middle = (p00 >> 32) + (p01 & 0xFFFFFFFFu) + (p10 & 0xFFFFFFFFu);
    const std::uint64_t high = p11 + (p01 >> 32) + (p10 >> 32) + (middle >> 32); // bits 64…127
    const std::int64_t saturated = negative ? INT64_MIN : INT64_MAX;
    if ((high >> 31) != 0) {
        return saturated;
    }
    std::uint64_t q = (high << 32) | (middle & 0xFFFFFFFFu);
    if ((p00 & 0xFFFFFFFFu) >= 0x80000000u) {
        ++q; // the dropped low 32 bits are half or more
    }
    if (q > static_cast<std::uint64_t>(INT64_MAX)) {
        return saturated;
    }
    return negative ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
}

/// Clamp a 64-bit value into int32.
constexpr std::int32_t saturate32(std::int64_t v) noexcept {
    if (v > INT32_MAX) {
        return INT32_MAX;
    }
    if (v < INT32_MIN) {
        return INT32_MIN;
    }
    return static_cast<std::int32_t>(v);
}

} // namespace kr::core::detail
