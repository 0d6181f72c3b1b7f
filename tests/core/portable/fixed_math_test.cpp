// Fixed-point elementary functions against the target's own libm (double), on strided sweeps of
// the whole domain. tests/core/fixed_math_test.cpp runs the dense sweeps against long double.
#include <cmath>

#include "kr/core/number/fixed_math.hpp"
#include "kr_test.hpp"
#include "support/fixed_sweep.hpp"
#include "support/test_rng.hpp"

namespace {
using kr::core::fixed;
using kr::core::q16_16;
using kr::core::q3_29;

// About 3000 points per function keeps a Cortex-M0 run (soft-float libm) well under a second.
constexpr std::int64_t stride_all = 1431655; // ≈ 2^32 / 3000

template <int Frac>
void check_unary() {
    using fx = fixed<Frac>;
    const auto s = kr::test::sweep_unary<Frac, double>(
        INT32_MIN, INT32_MAX, stride_all, [](fx x) { return kr::core::sqrt(x); },
        [](double v) { return v < 0 ? 0.0 : std::sqrt(v); });
    KR_CHECK_NEAR(s.max_error_lsb, 0, 0.5 + 1e-6);
    const auto sn = kr::test::sweep_unary<Frac, double>(
        INT32_MIN, INT32_MAX, stride_all, [](fx x) { return kr::core::sin(x); }, [](double v) { return std::sin(v); });
    KR_CHECK_NEAR(sn.max_error_lsb, 0, 2);
    const auto cs = kr::test::sweep_unary<Frac, double>(
        INT32_MIN, INT32_MAX, stride_all, [](fx x) { return kr::core::cos(x); }, [](double v) { return std::cos(v); });
    KR_CHECK_NEAR(cs.max_error_lsb, 0, 2);
    const std::int64_t one = fx::one_raw;
    const auto ac = kr::test::sweep_unary<Frac, double>(
        -one, one, 2 * one / 3001, [](fx x) { return kr::core::acos(x); }, [](double v) { return std::acos(v); });
    KR_CHECK_NEAR(ac.max_error_lsb, 0, 8);
    const auto as = kr::test::sweep_unary<Frac, double>(
        -one, one, 2 * one / 3001, [](fx x) { return kr::core::asin(x); }, [](double v) { return std::asin(v); });
    KR_CHECK_NEAR(as.max_error_lsb, 0, 8);
    kr::test::test_rng rng(42);
    const auto at = kr::test::sweep_binary<Frac, double>(
        rng, 3000, [](fx y, fx x) { return kr::core::atan2(y, x); },
        [](double y, double x) { return std::atan2(y, x); });
    KR_CHECK_NEAR(at.max_error_lsb, 0, 4);
}

} // namespace

KR_TEST(fixed_math_q16_16_within_bounds) { check_unary<16>(); }
KR_TEST(fixed_math_q3_29_within_bounds) { check_unary<29>(); }

KR_TEST(fixed_math_exact_points) {
    KR_CHECK(kr::core::sqrt(q16_16(4)).raw() == 2 * 65536);
    KR_CHECK(kr::core::sqrt(q16_16(-4)).raw() == 0);
    KR_CHECK(kr::core::sin(q16_16()).raw() == 0);
    KR_CHECK(kr::core::cos(q3_29()).raw() == (1 << 29));
    KR_CHECK(kr::core::atan2(q16_16(), q16_16()).raw() == 0);
    // atan2(0, −1) = +π, never −π.
    KR_CHECK(kr::core::atan2(q16_16(), q16_16(-1)).raw() == 205887); // π·2^16 = 205887.4
    KR_CHECK(kr::core::acos(q16_16(2)).raw() == 0);                  // clamped to acos(1)
}
