// Dense accuracy sweeps of the fixed-point functions against long double (64-bit mantissa),
// over the whole input domain of each format. The measured worst case is printed so that
// docs/math.md can quote it; the assertions are the contract of fixed_math.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "kr/core/number/fixed_math.hpp"
#include "support/fixed_sweep.hpp"
#include "support/test_rng.hpp"

namespace {
using kr::core::fixed;
using kr::test::sweep_result;
using real = long double;

constexpr std::int64_t i32_min = INT32_MIN;
constexpr std::int64_t i32_max = INT32_MAX;

void report(const char* what, const sweep_result& s) {
    std::printf("  %-22s max error %.4f LSB over %llu inputs (worst at raw %lld, %lld)\n", what, s.max_error_lsb,
                static_cast<unsigned long long>(s.count), static_cast<long long>(s.worst_raw),
                static_cast<long long>(s.worst_raw2));
}

sweep_result merge(sweep_result a, const sweep_result& b) {
    if (b.max_error_lsb > a.max_error_lsb) {
        a.max_error_lsb = b.max_error_lsb;
        a.worst_raw = b.worst_raw;
        a.worst_raw2 = b.worst_raw2;
    }
    a.count += b.count;
    return a;
}

// A coarse pass over the whole domain plus a dense pass around zero, where relative
// precision matters most.
template <int Frac, typename F, typename Ref>
sweep_result whole_domain(F f, Ref ref, std::int64_t lo = i32_min, std::int64_t hi = i32_max,
                          std::int64_t stride = 1021) {
    sweep_result s = kr::test::sweep_unary<Frac, real>(lo, hi, stride, f, ref);
    const std::int64_t near_lo = lo < -(1 << 20) ? -(1 << 20) : lo;
    const std::int64_t near_hi = hi > (1 << 20) ? (1 << 20) : hi;
    return merge(s, kr::test::sweep_unary<Frac, real>(near_lo, near_hi, 1, f, ref));
}

template <int Frac>
void sqrt_is_correctly_rounded() {
    using fx = fixed<Frac>;
    const auto s = whole_domain<Frac>([](fx x) { return kr::core::sqrt(x); }, [](real v) { return std::sqrt(v); }, 0,
                                      i32_max, 257);
    report("sqrt", s);
    EXPECT_LT(s.max_error_lsb, 0.5);
}

template <int Frac>
void sin_cos_within_2_lsb() {
    using fx = fixed<Frac>;
    const auto s = whole_domain<Frac>([](fx x) { return kr::core::sin(x); }, [](real v) { return std::sin(v); });
    const auto c = whole_domain<Frac>([](fx x) { return kr::core::cos(x); }, [](real v) { return std::cos(v); });
    report("sin", s);
    report("cos", c);
    EXPECT_LE(s.max_error_lsb, 2.0);
    EXPECT_LE(c.max_error_lsb, 2.0);
}

template <int Frac>
void atan2_within_4_lsb() {
    using fx = fixed<Frac>;
    kr::test::test_rng rng(1000 + Frac);
    const auto s = kr::test::sweep_binary<Frac, real>(
        rng, 2000000, [](fx y, fx x) { return kr::core::atan2(y, x); },
        [](real y, real x) { return std::atan2(y, x); });
    report("atan2", s);
    EXPECT_LE(s.max_error_lsb, 4.0);
}

template <int Frac>
void acos_asin_within_8_lsb() {
    using fx = fixed<Frac>;
    const std::int64_t one = fx::one_raw;
    // Q16.16 has 131073 inputs in [−1, 1]: all of them. Q3.29 is strided, plus both ends densely.
    const std::int64_t stride = Frac <= 16 ? 1 : 97;
    auto acos_f = [](fx x) { return kr::core::acos(x); };
    auto acos_r = [](real v) { return std::acos(v); };
    auto asin_f = [](fx x) { return kr::core::asin(x); };
    auto asin_r = [](real v) { return std::asin(v); };
    auto ac = kr::test::sweep_unary<Frac, real>(-one, one, stride, acos_f, acos_r);
    ac =
        merge(ac, kr::test::sweep_unary<Frac, real>(one - 200000 > -one ? one - 200000 : -one, one, 1, acos_f, acos_r));
    ac = merge(ac,
               kr::test::sweep_unary<Frac, real>(-one, -one + 200000 < one ? -one + 200000 : one, 1, acos_f, acos_r));
    auto as = kr::test::sweep_unary<Frac, real>(-one, one, stride, asin_f, asin_r);
    as =
        merge(as, kr::test::sweep_unary<Frac, real>(one - 200000 > -one ? one - 200000 : -one, one, 1, asin_f, asin_r));
    report("acos", ac);
    report("asin", as);
    EXPECT_LE(ac.max_error_lsb, 8.0);
    EXPECT_LE(as.max_error_lsb, 8.0);
}

TEST(FixedMath, Q16_16SqrtCorrectlyRounded) { sqrt_is_correctly_rounded<16>(); }
TEST(FixedMath, Q3_29SqrtCorrectlyRounded) { sqrt_is_correctly_rounded<29>(); }
TEST(FixedMath, Q16_16SinCosWithin2Lsb) { sin_cos_within_2_lsb<16>(); }
TEST(FixedMath, Q3_29SinCosWithin2Lsb) { sin_cos_within_2_lsb<29>(); }
TEST(FixedMath, Q16_16Atan2Within4Lsb) { atan2_within_4_lsb<16>(); }
TEST(FixedMath, Q3_29Atan2Within4Lsb) { atan2_within_4_lsb<29>(); }
TEST(FixedMath, Q16_16AcosAsinWithin8Lsb) { acos_asin_within_8_lsb<16>(); }
TEST(FixedMath, Q3_29AcosAsinWithin8Lsb) { acos_asin_within_8_lsb<29>(); }

TEST(FixedMath, SqrtOfEverySmallIntegerRadicandIsExactOrNearest) {
    // Every raw below 2^22 in Q16.16: the radicand raw·2^16, checked with integer arithmetic.
    for (std::uint32_t raw = 0; raw < (1u << 22); ++raw) {
        const std::uint64_t n = static_cast<std::uint64_t>(raw) << 16;
        const auto r = static_cast<std::uint64_t>(
            kr::core::sqrt(kr::core::q16_16::from_raw(static_cast<std::int32_t>(raw))).raw());
        // r is nearest iff (r − ½)² ≤ n < (r + ½)², i.e. 4r² − 4r + 1 ≤ 4n < 4r² + 4r + 1.
        ASSERT_LE(4 * r * r - (r > 0 ? 4 * r - 1 : 0), 4 * n + (r == 0 ? 0 : 0)) << raw;
        ASSERT_LT(4 * n, 4 * r * r + 4 * r + 1) << raw;
    }
}

} // namespace

namespace {

template <int Frac>
void hypot_is_correctly_rounded() {
    using fx = kr::core::fixed<Frac>;
    kr::test::test_rng rng(77 + Frac);
    double worst = 0;
    for (int n = 0; n < 500000; ++n) {
        // Random magnitudes down to a few LSB: short vectors are where squaring in Q format fails.
        const std::int32_t a = rng.next_i32() >> (2 + rng.next_u64() % 30);
        const std::int32_t b = rng.next_i32() >> (2 + rng.next_u64() % 30);
        const std::int32_t c = rng.next_i32() >> (2 + rng.next_u64() % 30);
        const long double exact = std::sqrt(static_cast<long double>(a) * a + static_cast<long double>(b) * b +
                                            static_cast<long double>(c) * c);
        const auto r = kr::core::hypot(fx::from_raw(a), fx::from_raw(b), fx::from_raw(c));
        const double err = static_cast<double>(std::fabs(static_cast<long double>(r.raw()) - exact));
        worst = err > worst ? err : worst;
        const long double exact2 = std::sqrt(static_cast<long double>(a) * a + static_cast<long double>(b) * b);
        ASSERT_LT(std::fabs(static_cast<long double>(kr::core::hypot(fx::from_raw(a), fx::from_raw(b)).raw()) - exact2),
                  0.5L);
    }
    std::printf("  hypot3                 max error %.4f LSB\n", worst);
    EXPECT_LT(worst, 0.5);
}

TEST(FixedMath, Q16_16HypotCorrectlyRounded) { hypot_is_correctly_rounded<16>(); }
TEST(FixedMath, Q3_29HypotCorrectlyRounded) { hypot_is_correctly_rounded<29>(); }

TEST(FixedMath, ShortVectorLengthIsNotFlushedToZero) {
    // 0.001² is below Q16.16's step: a naive √(x·x) returns 0 here.
    const auto x = kr::core::q16_16::from_double(0.001);
    EXPECT_EQ((x * x).raw(), 0);
    EXPECT_EQ(kr::core::hypot(x, kr::core::q16_16()).raw(), x.raw());
}

} // namespace
