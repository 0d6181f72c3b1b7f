// Fixed-point elementary functions. See fixed_math.hpp for the accuracy contract.
//
// The constants below are exact roundings computed with rational arithmetic (see
// docs/math.md, "Fixed-point constants"); they are integers so that every target — x86 with an
// 80-bit long double, ARM with a 64-bit one — produces bit-identical results.
#include "kr/core/number/fixed_math.hpp"

#include <cstdint>

#include "kr/core/number/wide_int.hpp"

namespace kr::core {
namespace {

using detail::shift_round;
using std::int32_t;
using std::int64_t;
using std::uint32_t;
using std::uint64_t;

constexpr uint64_t pi_over_2_q62 = 0x6487ed5110b4611aull; // round(π/2 · 2^62)
constexpr int64_t two_over_pi_q32 = 2734261102;           // round(2/π · 2^32)
constexpr uint64_t tan_pi_8_q32 = 1779033704;             // round((√2 − 1) · 2^32)

constexpr int64_t pi_over_4_q31 = static_cast<int64_t>((pi_over_2_q62 + (1ull << 31)) >> 32);
constexpr int64_t pi_over_2_q31 = static_cast<int64_t>((pi_over_2_q62 + (1ull << 30)) >> 31);
constexpr int64_t pi_q31 = static_cast<int64_t>((pi_over_2_q62 + (1ull << 29)) >> 30);

// Taylor coefficients in Q31: 1/3!, 1/5!, … 1/11! and 1/2!, 1/4!, … 1/12!.
constexpr int64_t sin_c[] = {357913941, 17895697, 426088, 5918, 54};
constexpr int64_t cos_c[] = {1073741824, 89478485, 2982616, 53261, 592, 4};

constexpr int64_t mul_q31(int64_t a, int64_t b) { return shift_round(a * b, 31); }

struct sin_cos_q31 {
    int64_t sin;
    int64_t cos;
};

// sin and cos of raw · 2^−frac, in Q31 (cos(0) = 2^31 exactly).
sin_cos_q31 sin_cos_of_raw(int32_t raw, int frac) {
    // Quadrant n = round(x · 2/π); an error of one in n only widens |r| slightly past π/4,
    // where the polynomials are still far more accurate than 2^−31.
    const int64_t n = (static_cast<int64_t>(raw) * two_over_pi_q32 + (int64_t{1} << (frac + 31))) >> (frac + 32);
    // r = x − n·π/2 in units of 2^−(frac+30): x is exact there, π/2 carries 30 extra bits.
    const int64_t half_pi = static_cast<int64_t>((pi_over_2_q62 + (uint64_t{1} << (31 - frac))) >> (32 - frac));
    const int64_t r_wide = (static_cast<int64_t>(raw) << 30) - n * half_pi;
    const int64_t r = shift_round(r_wide, frac - 1); // Q31
    const int64_t z = mul_q31(r, r);

    int64_t hs = -sin_c[4];
    hs = sin_c[3] + mul_q31(z, hs);
    hs = -sin_c[2] + mul_q31(z, hs);
    hs = sin_c[1] + mul_q31(z, hs);
    hs = -sin_c[0] + mul_q31(z, hs);
    const int64_t s = r + mul_q31(mul_q31(r, z), hs);

    int64_t hc = cos_c[5];
    hc = -cos_c[4] + mul_q31(z, hc);
    hc = cos_c[3] + mul_q31(z, hc);
    hc = -cos_c[2] + mul_q31(z, hc);
    hc = cos_c[1] + mul_q31(z, hc);
    hc = -cos_c[0] + mul_q31(z, hc);
    const int64_t c = (int64_t{1} << 31) + mul_q31(z, hc);

    switch (n & 3) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
    }
}

// 1/3, 1/5, … 1/21 in unsigned Q32: the arctangent's series without its first term, up to
// z^21 — the first term left out, z^23/23, is below 7.5·10^−11 (a sixth of Q31's step) for
// z ≤ tan(π/8), and the series alternates, so its sum is off by less than that.
constexpr uint32_t atan_c_q32[] = {1431655765, 858993459, 613566757, 477218588, 390451572,
                                   330382100,  286331153, 252645135, 226050910, 204522252};

// atan(z) for z in Q31, 0 <= z <= tan(π/8) (a little beyond is fine); result in Q31 radians.
// atan z = z − z·w·H(w), with w = z² and H(w) = 1/3 − w/5 + w²/7 − …: for w < tan²(π/8) < 0.18
// every partial sum of H's Horner scheme, 1/(2k+3) − w·H_{k+1}, lies in (0, 1) (H_{k+1} is at
// most 1/(2k+5)), so the whole scheme runs in unsigned Q32 with one 32×32-bit product a term —
// on a Cortex-M0, a few 16-bit multiplies instead of a 64-bit multiply's library call.
int64_t atan_poly_q31(int64_t z) {
    const uint32_t z32 = static_cast<uint32_t>(z) << 1; // Q32
    const uint32_t w = detail::umul32x32_high_rounded(z32, z32);
    uint32_t h = atan_c_q32[9];
    for (int k = 8; k >= 0; --k) {
        h = atan_c_q32[k] - detail::umul32x32_high_rounded(w, h);
    }
    const uint32_t zwh = detail::umul32x32_high_rounded(z32, detail::umul32x32_high_rounded(w, h)); // Q32
    return z - static_cast<int64_t>((static_cast<uint64_t>(zwh) + 1) >> 1);
}

// num/den in Q31 rounded to nearest, for num <= den (so the quotient is at most 2^31).
int64_t ratio_q31(uint64_t num, uint64_t den) {
    // Keep the divisor within 32 bits; halving it costs at most 2^−32 relative.
    while (den > UINT32_MAX) {
        den >>= 1;
        num >>= 1;
    }
    const auto d = detail::udiv64_32(num << 31, static_cast<uint32_t>(den));
    int64_t q = d.quotient;
    if (static_cast<uint64_t>(d.remainder) * 2 >= den) {
        ++q;
    }
    return q;
}

// atan(num/den) for 0 <= num <= den, den > 0: result in Q31, [0, π/4].
int64_t atan_first_octant_q31(uint32_t num, uint32_t den) {
    if ((static_cast<uint64_t>(num) << 32) <= detail::umul32x32(den, static_cast<uint32_t>(tan_pi_8_q32))) {
        return atan_poly_q31(ratio_q31(num, den));
    }
    // atan(n/d) = π/4 − atan((d − n)/(d + n)), and (d − n)/(d + n) <= tan(π/8) here.
    const uint64_t diff = den - num;
    const uint64_t sum = static_cast<uint64_t>(den) + num;
    return pi_over_4_q31 - atan_poly_q31(ratio_q31(diff, sum));
}

constexpr uint32_t magnitude(int64_t v) { return static_cast<uint32_t>(v < 0 ? -v : v); }

// atan2 of two values on the same scale, |y|, |x| <= 2^32 − 1; result in Q31, (−π, π].
int64_t atan2_q31(int64_t y, int64_t x) {
    const uint32_t ay = magnitude(y);
    const uint32_t ax = magnitude(x);
    if (ax == 0 && ay == 0) {
        return 0;
    }
    int64_t a = ay <= ax ? atan_first_octant_q31(ay, ax) : pi_over_2_q31 - atan_first_octant_q31(ax, ay);
    if (x < 0) {
        a = pi_q31 - a;
    }
    return y < 0 ? -a : a;
}

template <int Frac>
fixed<Frac> from_q31(int64_t v) {
    return fixed<Frac>::from_raw(detail::saturate32(shift_round(v, 31 - Frac)));
}

// sqrt(1 − x²) in Q31 for raw in [−2^Frac, 2^Frac], from the exact (1 − x)(1 + x).
template <int Frac>
int64_t sqrt_one_minus_square_q31(int32_t raw) {
    const uint64_t a = static_cast<uint64_t>((int64_t{1} << Frac) - raw);
    const uint64_t b = static_cast<uint64_t>((int64_t{1} << Frac) + raw);
    return detail::isqrt64_rounded((a * b) << (62 - 2 * Frac));
}

template <int Frac>
int32_t clamp_unit_raw(fixed<Frac> x) {
    const int32_t one = fixed<Frac>::one_raw;
    return x.raw() > one ? one : (x.raw() < -one ? -one : x.raw());
}

// √(Σ raw²) in raw units, correctly rounded: the sum of squares is exact in 64 bits.
int32_t hypot_raw(const int32_t* raw, int count) {
    uint64_t sum = 0;
    for (int n = 0; n < count; ++n) {
        const uint64_t m = magnitude(raw[n]);
        const uint64_t sq = m * m; // ≤ 2^62
        if (sum > UINT64_MAX - sq) {
            return INT32_MAX; // the root is ≥ 2^32 raw: saturate
        }
        sum += sq;
    }
    return detail::saturate32(detail::isqrt64_rounded(sum));
}

constexpr int64_t ln2_q31 = 1488522236; // round(ln 2 · 2^31)

// 2^f for f in [0, 1) given in Q31; result in Q31 (values in [1, 2)).
int64_t exp2_fraction_q31(int64_t f) {
    // e^y with y = f·ln 2 ≤ 0.694, Taylor to y^12: 1 + y(1 + y/2(1 + y/3(…))), written with the
    // coefficients 1/k! so each step is one multiply-add.
    const int64_t y = mul_q31(f, ln2_q31);
    constexpr int64_t inv_factorial[] = {1073741824, 357913941, 89478485, 17895697, 2982616, 426088,
                                         53261,      5918,      592,      54,       4};
    int64_t h = inv_factorial[10];
    for (int k = 9; k >= 0; --k) {
        h = inv_factorial[k] + mul_q31(y, h);
    }
    // 2^f = 1 + y + y²·h
    return (int64_t{1} << 31) + y + mul_q31(mul_q31(y, y), h);
}

} // namespace

template <int Out, int In>
fixed<Out> exp2_as(fixed<In> x) noexcept {
    const int32_t raw = x.raw();
    const int32_t n = raw >> In; // floor
    const int64_t f_q31 = static_cast<int64_t>(raw - static_cast<int32_t>(static_cast<uint32_t>(n) << In)) << (31 - In);
    const int64_t m = exp2_fraction_q31(f_q31); // Q31 in [1, 2)
    // result raw = m · 2^(n + Out − 31)
    const int64_t shift = static_cast<int64_t>(n) + Out - 31;
    if (shift >= 0) {
        return fixed<Out>::from_raw(shift >= 32 ? INT32_MAX : detail::saturate32(m << shift));
    }
    if (shift < -62) {
        return fixed<Out>{};
    }
    return fixed<Out>::from_raw(detail::saturate32(shift_round(m, static_cast<int>(-shift))));
}

template <int Frac>
fixed<Frac> exp2(fixed<Frac> x) noexcept {
    return exp2_as<Frac>(x);
}

template <int Out, int In>
fixed<Out> sin_as(fixed<In> x) noexcept {
    return from_q31<Out>(sin_cos_of_raw(x.raw(), In).sin);
}

template <int Out, int In>
fixed<Out> cos_as(fixed<In> x) noexcept {
    return from_q31<Out>(sin_cos_of_raw(x.raw(), In).cos);
}

template <int Frac>
fixed<Frac> hypot(fixed<Frac> a, fixed<Frac> b) noexcept {
    const int32_t raw[] = {a.raw(), b.raw()};
    return fixed<Frac>::from_raw(hypot_raw(raw, 2));
}

template <int Frac>
fixed<Frac> hypot(fixed<Frac> a, fixed<Frac> b, fixed<Frac> c) noexcept {
    const int32_t raw[] = {a.raw(), b.raw(), c.raw()};
    return fixed<Frac>::from_raw(hypot_raw(raw, 3));
}

template <int Frac>
fixed<Frac> hypot(fixed<Frac> a, fixed<Frac> b, fixed<Frac> c, fixed<Frac> d) noexcept {
    const int32_t raw[] = {a.raw(), b.raw(), c.raw(), d.raw()};
    return fixed<Frac>::from_raw(hypot_raw(raw, 4));
}

template <int Frac>
fixed<Frac> sqrt(fixed<Frac> x) noexcept {
    if (x.raw() <= 0) {
        return fixed<Frac>{};
    }
    const uint32_t r = detail::isqrt64_rounded(static_cast<uint64_t>(x.raw()) << Frac);
    return fixed<Frac>::from_raw(detail::saturate32(r));
}

template <int Frac>
fixed<Frac> sin(fixed<Frac> x) noexcept {
    return from_q31<Frac>(sin_cos_of_raw(x.raw(), Frac).sin);
}

template <int Frac>
fixed<Frac> cos(fixed<Frac> x) noexcept {
    return from_q31<Frac>(sin_cos_of_raw(x.raw(), Frac).cos);
}

template <int Frac>
fixed<Frac> atan2(fixed<Frac> y, fixed<Frac> x) noexcept {
    static_assert(Frac <= 29, "atan2 returns up to π, which needs Frac <= 29");
    return from_q31<Frac>(atan2_q31(y.raw(), x.raw()));
}

template <int Frac>
fixed<Frac> acos(fixed<Frac> x) noexcept {
    static_assert(Frac <= 29, "acos returns up to π, which needs Frac <= 29");
    const int32_t raw = clamp_unit_raw(x);
    const int64_t x_q31 = static_cast<int64_t>(raw) << (31 - Frac);
    return from_q31<Frac>(atan2_q31(sqrt_one_minus_square_q31<Frac>(raw), x_q31));
}

template <int Frac>
fixed<Frac> asin(fixed<Frac> x) noexcept {
    const int32_t raw = clamp_unit_raw(x);
    const int64_t x_q31 = static_cast<int64_t>(raw) << (31 - Frac);
    return from_q31<Frac>(atan2_q31(x_q31, sqrt_one_minus_square_q31<Frac>(raw)));
}

#define KR_INSTANTIATE_FIXED_MATH(F)                                                                                   \
    template fixed<F> sqrt(fixed<F>) noexcept;                                                                         \
    template fixed<F> sin(fixed<F>) noexcept;                                                                          \
    template fixed<F> cos(fixed<F>) noexcept;                                                                          \
    template fixed<F> atan2(fixed<F>, fixed<F>) noexcept;                                                              \
    template fixed<F> acos(fixed<F>) noexcept;                                                                         \
    template fixed<F> asin(fixed<F>) noexcept;                                                                         \
    template fixed<F> exp2(fixed<F>) noexcept;                                                                         \
    template fixed<F> hypot(fixed<F>, fixed<F>) noexcept;                                                              \
    template fixed<F> hypot(fixed<F>, fixed<F>, fixed<F>) noexcept;                                                    \
    template fixed<F> hypot(fixed<F>, fixed<F>, fixed<F>, fixed<F>) noexcept;

KR_INSTANTIATE_FIXED_MATH(16)
KR_INSTANTIATE_FIXED_MATH(29)

template fixed<29> sin_as<29, 16>(fixed<16>) noexcept;
template fixed<29> cos_as<29, 16>(fixed<16>) noexcept;
template fixed<29> exp2_as<29, 16>(fixed<16>) noexcept;
template fixed<29> sin_as<29, 25>(fixed<25>) noexcept;
template fixed<29> cos_as<29, 25>(fixed<25>) noexcept;
template fixed<16> exp2_as<16, 16>(fixed<16>) noexcept;
template fixed<29> exp2_as<29, 29>(fixed<29>) noexcept;

#undef KR_INSTANTIATE_FIXED_MATH

} // namespace kr::core
