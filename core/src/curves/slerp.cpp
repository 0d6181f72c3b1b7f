#include "kr/core/curves/slerp.hpp"

#include "kr/core/number/fixed_math.hpp"

namespace kr::core {
namespace {

template <typename U>
constexpr U small_angle() {
    return from_double<U>(1e-3);
}

template <typename U>
quat<U> combine(quat<U> a, quat<U> b, U wa, U wb) {
    return {wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z};
}

} // namespace

template <typename U>
slerp_arc<U> make_slerp_arc(quat<U> a, quat<U> b) noexcept {
    slerp_arc<U> arc;
    arc.flip = dot(a, b) < U(0);
    if (arc.flip) {
        b = -b;
    }
    arc.omega = U(2) * atan2(norm(a - b), norm(a + b));
    arc.sin_omega = sin(arc.omega);
    arc.cos_omega = cos(arc.omega);
    return arc;
}

template <typename U>
quat<U> slerp(quat<U> a, quat<U> b, const slerp_arc<U>& arc, U s) noexcept {
    if (arc.flip) {
        b = -b;
    }
    if (arc.omega < small_angle<U>()) {
        return normalized(combine(a, b, U(1) - s, s));
    }
    // sin((1 − s)Ω)/sin Ω = cos(sΩ) − cos Ω · sin(sΩ)/sin Ω: one sin/cos pair per sample.
    const U angle = s * arc.omega;
    const U wb = sin(angle) / arc.sin_omega;
    const U wa = cos(angle) - arc.cos_omega * wb;
    return combine(a, b, wa, wb);
}

template <typename U>
quat<U> slerp(quat<U> a, quat<U> b, U s) noexcept {
    return slerp(a, b, make_slerp_arc(a, b), s);
}

template <typename U>
quat<U> nlerp(quat<U> a, quat<U> b, U s) noexcept {
    if (dot(a, b) < U(0)) {
        b = -b;
    }
    return normalized(combine(a, b, U(1) - s, s));
}

template <typename U>
quat<U> slerp_time(quat<U> a, quat<U> b, micros num, micros den) noexcept {
    if constexpr (is_fixed_v<U>) {
        const q16_16 wide_s = unit_ratio<q16_16>(num, den);
        if (abs(wide_s) < q16_16::from_double(1.9)) {
            return slerp(a, b, unit_ratio<U>(num, den));
        }
        if (dot(a, b) < U(0)) {
            b = -b;
        }
        const quat<U> d = conjugate(a) * b; // the relative rotation, half-angle θ ∈ [0, π/2]
        const U vn = hypot(d.x, d.y, d.z);
        if (!(vn > U(0))) {
            return a;
        }
        const U theta = atan2(vn, d.w);
        // φ = s·θ in Q6.25 (±64 rad), rounded once from the exact θ·num/den.
        const fixed<25> phi = fixed<25>::from_raw(detail::muldiv_round(theta.raw() >> 4, num, den));
        const U c = cos_as<U::frac_bits>(phi);
        const U s = sin_as<U::frac_bits>(phi);
        const quat<U> power{c, d.x / vn * s, d.y / vn * s, d.z / vn * s};
        return a * power;
    } else {
        return slerp(a, b, unit_ratio<U>(num, den));
    }
}

template <typename U>
quat<U> quat_catmull_rom(quat<U> q0, quat<U> q1, quat<U> q2, quat<U> q3, micros t0, micros t1, micros t2, micros t3,
                         micros t) noexcept {
    const quat<U> a1 = slerp_time(q0, q1, t - t0, t1 - t0);
    const quat<U> a2 = slerp_time(q1, q2, t - t1, t2 - t1);
    const quat<U> a3 = slerp_time(q2, q3, t - t2, t3 - t2);
    const quat<U> b1 = slerp_time(a1, a2, t - t0, t2 - t0);
    const quat<U> b2 = slerp_time(a2, a3, t - t1, t3 - t1);
    return normalized(slerp_time(b1, b2, t - t1, t2 - t1));
}

#define KR_INSTANTIATE(U)                                                                                              \
    template slerp_arc<U> make_slerp_arc(quat<U>, quat<U>) noexcept;                                                   \
    template quat<U> slerp(quat<U>, quat<U>, const slerp_arc<U>&, U) noexcept;                                         \
    template quat<U> slerp(quat<U>, quat<U>, U) noexcept;                                                              \
    template quat<U> nlerp(quat<U>, quat<U>, U) noexcept;                                                              \
    template quat<U> slerp_time(quat<U>, quat<U>, micros, micros) noexcept;                                            \
    template quat<U> quat_catmull_rom(quat<U>, quat<U>, quat<U>, quat<U>, micros, micros, micros, micros,              \
                                      micros) noexcept;
KR_INSTANTIATE(float)
KR_INSTANTIATE(double)
KR_INSTANTIATE(q3_29)
#undef KR_INSTANTIATE

} // namespace kr::core
