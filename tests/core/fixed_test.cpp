// Fixed-point arithmetic against exact 128-bit integer arithmetic on random operands.
#include <gtest/gtest.h>

#include "kr/core/number/fixed.hpp"
#include "support/test_rng.hpp"

namespace {
using kr::core::fixed;

__int128 clamp32(__int128 v) { return v > INT32_MAX ? INT32_MAX : (v < INT32_MIN ? INT32_MIN : v); }

// floor division for __int128 with a positive divisor
__int128 floor_div(__int128 a, __int128 b) {
    __int128 q = a / b;
    if ((a % b != 0) && (a < 0)) {
        --q;
    }
    return q;
}

template <int Frac>
void check_random_operands(std::uint64_t seed) {
    kr::test::test_rng rng(seed);
    for (int n = 0; n < 200000; ++n) {
        const std::int32_t a = rng.next_i32() >> (rng.next_u64() % 31);
        const std::int32_t b = rng.next_i32() >> (rng.next_u64() % 31);
        const auto fa = fixed<Frac>::from_raw(a);
        const auto fb = fixed<Frac>::from_raw(b);
        ASSERT_EQ((fa + fb).raw(), clamp32(static_cast<__int128>(a) + b));
        ASSERT_EQ((fa - fb).raw(), clamp32(static_cast<__int128>(a) - b));
        // ×: round half up = floor(p / 2^F + 1/2) = floor((2p + 2^F) / 2^(F+1)).
        const __int128 p = static_cast<__int128>(a) * b;
        const __int128 expected_mul =
            floor_div(2 * p + (static_cast<__int128>(1) << Frac), static_cast<__int128>(1) << (Frac + 1));
        ASSERT_EQ((fa * fb).raw(), clamp32(expected_mul)) << a << " * " << b;
        if (b != 0) {
            // ÷: nearest, ties away from zero.
            const __int128 num = static_cast<__int128>(a) << Frac;
            const __int128 an = num < 0 ? -num : num;
            const __int128 ab = b < 0 ? -static_cast<__int128>(b) : b;
            __int128 q = an / ab;
            if (2 * (an % ab) >= ab) {
                ++q;
            }
            if ((num < 0) != (b < 0)) {
                q = -q;
            }
            ASSERT_EQ((fa / fb).raw(), clamp32(q)) << a << " / " << b;
        }
    }
}

TEST(Fixed, Q16_16ArithmeticMatchesExactIntegers) { check_random_operands<16>(1); }
TEST(Fixed, Q3_29ArithmeticMatchesExactIntegers) { check_random_operands<29>(2); }

TEST(Fixed, FromDoubleIsNearestTiesAwayFromZero) {
    using q = kr::core::q16_16;
    kr::test::test_rng rng(3);
    for (int n = 0; n < 100000; ++n) {
        const double v = rng.uniform(-40000, 40000);
        const long double scaled = static_cast<long double>(v) * 65536.0L;
        const long double expected = clamp32(static_cast<__int128>(scaled < 0 ? scaled - 0.5L : scaled + 0.5L));
        ASSERT_EQ(q::from_double(v).raw(), static_cast<std::int32_t>(expected)) << v;
    }
    EXPECT_EQ(q::from_double(std::numeric_limits<double>::quiet_NaN()).raw(), 0);
    EXPECT_EQ(q::from_double(std::numeric_limits<double>::infinity()).raw(), INT32_MAX);
}

TEST(Fixed, ConvertRoundsHalfUpAndSaturates) {
    using kr::core::q16_16;
    using kr::core::q3_29;
    kr::test::test_rng rng(4);
    for (int n = 0; n < 100000; ++n) {
        const std::int32_t raw = rng.next_i32();
        const auto from = q3_29::from_raw(raw);
        const __int128 expected = floor_div(2 * static_cast<__int128>(raw) + (1 << 13), 1 << 14);
        ASSERT_EQ(q16_16::convert(from).raw(), clamp32(expected));
        const auto small = q16_16::from_raw(raw >> 14);
        ASSERT_EQ(q3_29::convert(small).raw(), clamp32(static_cast<__int128>(raw >> 14) << 13));
    }
}

} // namespace

namespace {

// mul_q32_round (the fixed-point player's map slope) against the exact 128-bit product.
TEST(WideInt, MulQ32RoundMatchesExact128BitArithmetic) {
    kr::test::test_rng rng(77);
    auto exact = [](std::int64_t a, std::int64_t b) -> __int128 {
        const __int128 p = static_cast<__int128>(a) * b;
        const __int128 m = p < 0 ? -p : p;
        const __int128 q = (m + (static_cast<__int128>(1) << 31)) >> 32; // ties away from zero
        const __int128 r = p < 0 ? -q : q;
        return r > INT64_MAX ? INT64_MAX : (r < INT64_MIN ? INT64_MIN : r);
    };
    for (int n = 0; n < 200000; ++n) {
        const auto a = static_cast<std::int64_t>(rng.next_u64()) >> (rng.next_u64() % 63);
        const auto b = static_cast<std::int64_t>(rng.next_u64()) >> (rng.next_u64() % 63);
        ASSERT_EQ(static_cast<__int128>(kr::core::detail::mul_q32_round(a, b)), exact(a, b)) << a << " × " << b;
    }
    EXPECT_EQ(kr::core::detail::mul_q32_round(3, std::int64_t{1} << 31), 2); // 1.5 → 2
    EXPECT_EQ(kr::core::detail::mul_q32_round(-3, std::int64_t{1} << 31), -2);
    EXPECT_EQ(kr::core::detail::mul_q32_round(INT64_MAX, INT64_MAX), INT64_MAX);
    EXPECT_EQ(kr::core::detail::mul_q32_round(INT64_MIN + 1, INT64_MAX), INT64_MIN);
}

} // namespace
