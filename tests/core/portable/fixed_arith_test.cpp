// Fixed-point arithmetic rules (fixed.hpp), checked on every target: the same raw results are
// required everywhere, so host and Cortex-M playback agree bit for bit.
#include <initializer_list>

#include "kr/core/number/fixed.hpp"
#include "kr/core/number/fixed_divisor.hpp"
#include "kr/core/number/numeric.hpp"
#include "kr_test.hpp"

#include "support/test_rng.hpp"

using kr::core::q16_16;
using kr::core::q3_29;

KR_TEST(fixed_from_int_and_double) {
    KR_CHECK(q16_16(3).raw() == 3 * 65536);
    KR_CHECK(q16_16::from_double(1.5).raw() == 98304);
    KR_CHECK(q16_16::from_double(-1.5).raw() == -98304);
    // Ties away from zero: 0.5 LSB above and below zero.
    KR_CHECK(q16_16::from_double(0.5 / 65536).raw() == 1);
    KR_CHECK(q16_16::from_double(-0.5 / 65536).raw() == -1);
    KR_CHECK(q16_16::from_double(1e9).raw() == INT32_MAX);
    KR_CHECK(q16_16::from_double(-1e9).raw() == INT32_MIN);
    KR_CHECK(q3_29::from_double(1.0).raw() == (1 << 29));
}

KR_TEST(fixed_add_sub_saturate) {
    const q16_16 big = q16_16::from_double(30000);
    KR_CHECK((big + big).raw() == INT32_MAX);
    KR_CHECK((-big - big).raw() == INT32_MIN);
    KR_CHECK((-q16_16::lowest()).raw() == INT32_MAX);
    KR_CHECK((q16_16(2) - q16_16(5)).raw() == -3 * 65536);
}

KR_TEST(fixed_multiply_rounds_half_up) {
    const q16_16 half_lsb = q16_16::from_raw(1);
    // 1 LSB × 0.5 = 0.5 LSB → rounds up to 1; −1 LSB × 0.5 = −0.5 LSB → rounds up to 0.
    KR_CHECK((half_lsb * q16_16::from_double(0.5)).raw() == 1);
    KR_CHECK((-half_lsb * q16_16::from_double(0.5)).raw() == 0);
    KR_CHECK((q16_16::from_double(1.5) * q16_16::from_double(-2.25)).raw() == q16_16::from_double(-3.375).raw());
    KR_CHECK((q16_16(200) * q16_16(200)).raw() == INT32_MAX);
    KR_CHECK((q16_16(200) * q16_16(-200)).raw() == INT32_MIN);
}

KR_TEST(fixed_divide_rounds_half_away) {
    // 1 LSB / 2 = 0.5 LSB → 1 (away from zero); −1 LSB / 2 → −1.
    KR_CHECK((q16_16::from_raw(1) / q16_16(2)).raw() == 1);
    KR_CHECK((q16_16::from_raw(-1) / q16_16(2)).raw() == -1);
    KR_CHECK((q16_16(1) / q16_16(3)).raw() == 21845); // 65536/3 = 21845.33
    KR_CHECK((q16_16(2) / q16_16(3)).raw() == 43691); // 43690.67
    KR_CHECK((q16_16(-7) / q16_16(2)).raw() == -229376);
    KR_CHECK((q16_16(1) / q16_16()).raw() == INT32_MAX);
    KR_CHECK((q16_16(-1) / q16_16()).raw() == INT32_MIN);
    KR_CHECK((q16_16() / q16_16()).raw() == 0);
    KR_CHECK((q16_16(30000) / q16_16::from_double(0.001)).raw() == INT32_MAX);
}

KR_TEST(fixed_divide_matches_exact_quotient) {
    // Against the exact rational result computed with 64-bit integers (hosted and bare metal).
    kr::test::test_rng rng(7);
    for (int n = 0; n < 2000; ++n) {
        const std::int32_t a = rng.next_i32() >> (rng.next_u64() & 15u);
        std::int32_t b = rng.next_i32() >> (rng.next_u64() & 15u);
        if (b == 0) {
            b = 1;
        }
        const std::int64_t num = static_cast<std::int64_t>(a) * 65536;
        const std::int64_t mag_num = num < 0 ? -num : num;
        const std::int64_t mag_den = b < 0 ? -static_cast<std::int64_t>(b) : b;
        std::int64_t q = mag_num / mag_den;
        if ((mag_num % mag_den) * 2 >= mag_den) {
            ++q;
        }
        if ((num < 0) != (b < 0)) {
            q = -q;
        }
        const std::int64_t expected = q > INT32_MAX ? INT32_MAX : (q < INT32_MIN ? INT32_MIN : q);
        KR_CHECK((q16_16::from_raw(a) / q16_16::from_raw(b)).raw() == expected);
    }
}

KR_TEST(fixed_convert_between_formats) {
    const q3_29 third = q3_29::from_double(1.0 / 3.0);
    KR_CHECK(q16_16::convert(third).raw() == 21845);
    KR_CHECK(q3_29::convert(q16_16(1)).raw() == (1 << 29));
    KR_CHECK(q3_29::convert(q16_16(5)).raw() == INT32_MAX); // 5 is outside [−4, 4)
}

KR_TEST(wide_products_match_the_compilers) {
    // detail::mul32x32 / umul32x32 (16-bit partial products on Cortex-M0) against the compiler's
    // own 64-bit product (__aeabi_lmul there), over random operands of every magnitude and the
    // corners.
    using kr::core::detail::mul32x32;
    using kr::core::detail::umul32x32;
    using kr::core::detail::umul32x32_high_rounded;
    // round(a·b / 2^32), ties up, by the compiler's 64-bit product.
    auto high_rounded = [](std::uint32_t a, std::uint32_t b) {
        return static_cast<std::uint32_t>((static_cast<std::uint64_t>(a) * b + (std::uint64_t{1} << 31)) >> 32);
    };
    const std::int32_t corners[] = {0, 1, -1, INT32_MAX, INT32_MIN, 0xFFFF, -0x10000, 0x7FFF8000};
    for (const std::int32_t a : corners) {
        for (const std::int32_t b : corners) {
            KR_CHECK(mul32x32(a, b) == static_cast<std::int64_t>(a) * b);
            const auto ua = static_cast<std::uint32_t>(a), ub = static_cast<std::uint32_t>(b);
            KR_CHECK(umul32x32(ua, ub) == static_cast<std::uint64_t>(ua) * ub);
            KR_CHECK(umul32x32_high_rounded(ua, ub) == high_rounded(ua, ub));
        }
    }
    // The rounding's edge: low words just below and at 2^31 (a·b with b = 2^k ± 1 puts a's bits
    // there), and the largest operands, where every partial sum is at its bound.
    for (std::uint32_t k = 0; k < 32; ++k) {
        for (const std::uint32_t a : {0xFFFFFFFFu, 0x80000000u, 0x7FFFFFFFu, 0xFFFF0001u, 0x10001u}) {
            const std::uint32_t b = std::uint32_t{1} << k;
            KR_CHECK(umul32x32_high_rounded(a, b) == high_rounded(a, b));
            KR_CHECK(umul32x32_high_rounded(a, b - 1) == high_rounded(a, b - 1));
            KR_CHECK(umul32x32_high_rounded(a, b + 1) == high_rounded(a, b + 1));
        }
    }
    kr::test::test_rng rng(31);
    for (int n = 0; n < 4000; ++n) {
        const std::int32_t a = rng.next_i32() >> (rng.next_u64() & 31u);
        const std::int32_t b = rng.next_i32() >> (rng.next_u64() & 31u);
        KR_CHECK(mul32x32(a, b) == static_cast<std::int64_t>(a) * b);
        const auto ua = static_cast<std::uint32_t>(rng.next_u64()), ub = static_cast<std::uint32_t>(rng.next_u64());
        KR_CHECK(umul32x32(ua, ub) == static_cast<std::uint64_t>(ua) * ub);
        KR_CHECK(umul32x32_high_rounded(ua, ub) == high_rounded(ua, ub));
    }
}

KR_TEST(signed_rounded_products_match_the_compilers) {
    // detail::add_mul_high_rounded (Thumb assembly on the M0: the linear fast path's product)
    // against the compiler's signed 64-bit product: v + ⌊(x·s + 2^31) / 2^32⌋ modulo 2^32.
    using kr::core::detail::add_mul_high_rounded;
    auto reference = [](std::int32_t v, std::uint32_t x, std::int32_t s) {
        const std::int64_t high = (static_cast<std::int64_t>(x) * s + (std::int64_t{1} << 31)) >> 32;
        return static_cast<std::int32_t>(static_cast<std::uint32_t>(v) + static_cast<std::uint32_t>(high));
    };
    const std::int32_t values[] = {0, 1, -1, INT32_MAX, INT32_MIN, 0x12345678, -0x4000};
    const std::uint32_t times[] = {0, 1, 0x7FFFFFFFu, 0x80000000u, 0xFFFFFFFFu, 0xFFFF0001u, 0x10001u, 0x8000u};
    const std::int32_t slopes[] = {0, 1, -1, INT32_MAX, INT32_MIN, 0x7FFF8000, -0x7FFF8000, 0xFFFF, -0x10000};
    for (const std::int32_t v : values) {
        for (const std::uint32_t x : times) {
            for (const std::int32_t s : slopes) {
                KR_CHECK(add_mul_high_rounded(v, x, s) == reference(v, x, s));
            }
        }
    }
    // The rounding's edge, either sign: products whose low word is just below, at and above 2^31.
    for (std::uint32_t k = 0; k < 31; ++k) {
        for (const std::uint32_t x : {0xFFFFFFFFu, 0x80000000u, 0x7FFFFFFFu, 0x10001u}) {
            for (const std::int32_t s : {std::int32_t{1} << k, -(std::int32_t{1} << k)}) {
                KR_CHECK(add_mul_high_rounded(7, x, s) == reference(7, x, s));
                KR_CHECK(add_mul_high_rounded(7, x, s - 1) == reference(7, x, s - 1));
                KR_CHECK(add_mul_high_rounded(7, x, s + 1) == reference(7, x, s + 1));
            }
        }
    }
    kr::test::test_rng rng(59);
    for (int n = 0; n < 4000; ++n) {
        const std::int32_t v = rng.next_i32();
        const auto x = static_cast<std::uint32_t>(rng.next_u64()) >> (rng.next_u64() & 31u);
        const std::int32_t s = rng.next_i32() >> (rng.next_u64() & 31u);
        KR_CHECK(add_mul_high_rounded(v, x, s) == reference(v, x, s));
    }
}

KR_TEST(prepared_divisors_divide_as_fixed_does) {
    // fixed_divisor (the envelope's division by dt) against fixed's own `/`, bit for bit, and
    // against the compiler's 64-bit division: round half away from zero, saturated. Divisors
    // of every magnitude — 1, powers of two and their neighbours, the tick lengths of 50 Hz to
    // 10 kHz in Q16.16, the largest — and numerators at the corners, around the rounding edges
    // and at random.
    using kr::core::fixed_divisor;
    auto reference = [](std::int32_t a, std::int32_t d) {
        const std::int64_t m = a < 0 ? -static_cast<std::int64_t>(a) : a;
        const std::uint64_t num = static_cast<std::uint64_t>(m) << 16;
        std::uint64_t q = num / static_cast<std::uint64_t>(d);
        q += (num % static_cast<std::uint64_t>(d)) * 2 >= static_cast<std::uint64_t>(d) ? 1 : 0;
        const std::int64_t s = a < 0 ? -static_cast<std::int64_t>(q) : static_cast<std::int64_t>(q);
        return static_cast<std::int32_t>(s > INT32_MAX ? INT32_MAX : (s < INT32_MIN ? INT32_MIN : s));
    };
    kr::test::test_rng rng(61);
    auto check = [&](std::int32_t a, std::int32_t d) {
        const fixed_divisor<q16_16> div(q16_16::from_raw(d));
        const q16_16 got = div.divide(q16_16::from_raw(a));
        KR_CHECK(got == q16_16::from_raw(a) / q16_16::from_raw(d));
        KR_CHECK(got.raw() == reference(a, d));
    };
    std::int32_t divisors[64] = {1,          2,          3,          655,   656,       66,
                                 1311,       262,        131,        7,     INT32_MAX, INT32_MAX - 1,
                                 0x40000000, 0x3FFFFFFF, 0x40000001, 65536, 65535,     65537};
    int count = 18;
    for (int k = 1; k < 31 && count + 2 <= 64; k += 2) {
        divisors[count++] = (std::int32_t{1} << k) + 1;
        divisors[count++] = (std::int32_t{1} << k) - 1;
    }
    for (int j = 0; j < count; ++j) {
        const std::int32_t d = divisors[j];
        const std::int32_t corners[] = {0,      1, -1, INT32_MAX, INT32_MIN, INT32_MIN + 1, 65536,
                                        -65536, d, -d, d / 2,     -(d / 2),  d / 2 + 1,     -(d / 2 + 1)};
        for (const std::int32_t a : corners) {
            check(a, d);
        }
        // Numerators whose quotient sits at a rounding edge: q·d/2^16 ± a little.
        for (int n = 0; n < 40; ++n) {
            const std::int64_t q = static_cast<std::int64_t>(rng.next_u64() % 0x7FFFFFFFu) >> (rng.next_u64() % 31u);
            const std::int64_t edge = (q * d * 2 + d) >> 17; // near (q + ½)·d / 2^16
            for (std::int64_t delta = -1; delta <= 1; ++delta) {
                const std::int64_t a = edge + delta;
                if (a >= INT32_MIN && a <= INT32_MAX) {
                    check(static_cast<std::int32_t>(a), d);
                    check(static_cast<std::int32_t>(-a), d);
                }
            }
        }
    }
    for (int n = 0; n < 20000; ++n) {
        const std::int32_t a = rng.next_i32() >> (rng.next_u64() % 32u);
        std::int32_t d = static_cast<std::int32_t>(rng.next_u64() & 0x7FFFFFFFu) >> (rng.next_u64() % 31u);
        check(a, d == 0 ? 1 : d);
    }
}

KR_TEST(wide_division_and_root_match_the_compilers) {
    // detail::udiv64_32 (Thumb assembly on Cortex-M) against the compiler's own 64-bit division
    // (__aeabi_uldivmod there), and isqrt64 (a 32-bit loop below 2^32) against the definition,
    // over random operands of every magnitude and the corners.
    using kr::core::detail::isqrt64;
    using kr::core::detail::udiv64_32;
    kr::test::test_rng rng(47);
    auto check_division = [](std::uint64_t n, std::uint32_t d) {
        const auto r = udiv64_32(n, d);
        if (d == 0 || (n >> 32) >= d) {
            KR_CHECK(r.overflow);
            return;
        }
        KR_CHECK(!r.overflow);
        KR_CHECK(r.quotient == n / d);
        KR_CHECK(r.remainder == n % d);
    };
    const std::uint32_t corner_divisors[] = {1, 2, 3, 655, 0xFFFF, 0x10000, 0x7FFFFFFF, 0x80000000u, 0xFFFFFFFFu};
    for (const std::uint32_t d : corner_divisors) {
        const std::uint64_t most = (std::uint64_t{d} << 32) - 1; // the largest n with a 32-bit quotient
        for (const std::uint64_t n : {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{d} - 1, std::uint64_t{d}, most,
                                      most - 1, most + 1, ~std::uint64_t{0}}) {
            check_division(n, d);
        }
    }
    for (int i = 0; i < 4000; ++i) {
        const auto d = static_cast<std::uint32_t>(rng.next_u64() >> (rng.next_u64() & 31u));
        const std::uint64_t n = rng.next_u64() >> (rng.next_u64() & 63u);
        check_division(n, d);
        check_division(n % (std::uint64_t{d == 0 ? 1u : d} << 32), d);
    }
    auto check_root = [](std::uint64_t n) {
        const auto r = isqrt64(n);
        const std::uint64_t root = r.root;
        KR_CHECK(root * root <= n);
        KR_CHECK(root == 0xFFFFFFFFu || (root + 1) * (root + 1) > n);
        KR_CHECK(r.remainder == n - root * root);
    };
    for (const std::uint64_t n :
         {std::uint64_t{0}, std::uint64_t{1}, std::uint64_t{2}, std::uint64_t{3}, std::uint64_t{0xFFFFFFFFu},
          std::uint64_t{0x100000000u}, std::uint64_t{0xFFFE0001u}, ~std::uint64_t{0}}) {
        check_root(n);
    }
    for (int i = 0; i < 4000; ++i) {
        check_root(rng.next_u64() >> (rng.next_u64() & 63u));
    }
}

KR_TEST(complementary_ratios_round_as_two_divisions) {
    // unit_ratio_and_rest (one division: the easing's s and 1 − s) against two unit_ratio calls,
    // bit for bit, at the remainders' edges (exact quotients, halves) and at random.
    using kr::core::micros;
    auto check = [](micros num, micros den) {
        q3_29 s{}, r{};
        kr::core::unit_ratio_and_rest(num, den, s, r);
        KR_CHECK(s == kr::core::unit_ratio<q3_29>(num, den));
        KR_CHECK(r == kr::core::unit_ratio<q3_29>(den - num, den));
    };
    for (const micros den : {micros{2}, micros{3}, micros{1024}, micros{1'000'000}, micros{999'999}, micros{INT32_MAX},
                             micros{INT32_MAX} + 1, micros{1} << 40}) {
        for (const micros num : {micros{1}, den / 2, den / 2 + 1, den - 1, den / 3, den / 4}) {
            if (num > 0 && num < den) {
                check(num, den);
            }
        }
    }
    kr::test::test_rng rng(67);
    for (int n = 0; n < 3000; ++n) {
        const auto den = static_cast<micros>(rng.next_u64() >> (33 + (rng.next_u64() % 30))) + 2;
        const auto num = static_cast<micros>(rng.next_u64() % static_cast<std::uint64_t>(den - 1)) + 1;
        check(num, den);
    }
}

KR_TEST(easing_shortcuts_round_as_the_multiply) {
    // easing.cpp's bounce multiplies by 2.75 and halves in_out's curve without operator*; the
    // shortcuts must round exactly as it does (half up) over the range they see (|a| ≤ 2^29).
    kr::test::test_rng rng(73);
    const q3_29 two_and_three_quarters = q3_29::from_double(2.75), half = q3_29::from_double(0.5);
    auto check = [&](std::int32_t a) {
        const q3_29 x = q3_29::from_raw(a);
        KR_CHECK(q3_29::from_raw(2 * a + ((3 * a + 2) >> 2)) == x * two_and_three_quarters);
        KR_CHECK(q3_29::from_raw((a >> 1) + (a & 1)) == x * half);
    };
    for (const std::int32_t a : {0, 1, -1, 2, -2, 3, -3, 1 << 29, -(1 << 29), (1 << 29) - 1, -(1 << 29) + 1}) {
        check(a);
    }
    for (int n = 0; n < 4000; ++n) {
        check(rng.next_i32() >> 2); // within ±2^29
    }
}
