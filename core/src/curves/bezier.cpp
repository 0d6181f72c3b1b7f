#include "kr/core/curves/bezier.hpp"

namespace kr::core {
namespace {

template <typename U>
struct x_curve {
    U x1;
    U x2;
    // Floating point: power basis, x(u) = ((a u + b) u + c) u, fast and exact enough.
    // Fixed point: Bernstein form, whose terms all stay within Q3.29's range.
    U value(U u) const {
        if constexpr (is_fixed_v<U>) {
            const U one(1), three(3);
            const U v = one - u;
            return three * (v * v * u * x1 + v * u * u * x2) + u * u * u;
        } else {
            const U c = U(3) * x1;
            const U b = U(3) * (x2 - x1) - c;
            const U a = U(1) - c - b;
            return ((a * u + b) * u + c) * u;
        }
    }
    U slope(U u) const {
        const U one(1), three(3);
        const U v = one - u;
        return three * (v * v * x1 + (v * u + v * u) * (x2 - x1) + u * u * (one - x2));
    }
};

template <typename U>
constexpr U solve_tolerance() {
    if constexpr (is_fixed_v<U>) {
        return U::from_raw(1);
    } else if constexpr (sizeof(U) == sizeof(float)) {
        return U(1e-7f);
    } else {
        return U(1e-14);
    }
}

} // namespace

template <typename V>
bezier_segment<V> make_bezier_segment(micros t0, V v0, micros out_dt, V out_dv, micros t1, V v1, micros in_dt,
                                      V in_dv) noexcept {
    using U = unit_t<V>;
    const micros len = t1 - t0;
    const micros h1 = out_dt < 0 ? 0 : out_dt;
    const micros h2 = in_dt > 0 ? 0 : -in_dt;
    bezier_segment<V> seg;
    seg.y0 = v0;
    seg.y3 = v1;
    if (h1 + h2 > len) {
        // Blender's correction: scale both handles by fac = len / (h1 + h2).
        const micros total = h1 + h2;
        seg.x1 = unit_ratio<U>(h1, total);
        seg.x2 = U(1) - unit_ratio<U>(h2, total);
        const U fac = unit_ratio<U>(len, total);
        seg.y1 = v0 + scale(out_dv, fac);
        seg.y2 = v1 + scale(in_dv, fac);
    } else {
        seg.x1 = unit_ratio<U>(h1, len);
        seg.x2 = U(1) - unit_ratio<U>(h2, len);
        seg.y1 = v0 + out_dv;
        seg.y2 = v1 + in_dv;
    }
    return seg;
}

template <typename V>
unit_t<V> solve_bezier_u(const bezier_segment<V>& seg, unit_t<V> s) noexcept {
    using U = unit_t<V>;
    const U zero(0), one(1);
    if (!(s > zero)) {
        return zero;
    }
    if (!(s < one)) {
        return one;
    }
    const x_curve<U> x{seg.x1, seg.x2};
    const U tol = solve_tolerance<U>();
    U lo = zero, hi = one;
    U u = s; // x(u) ≈ u for the default one-third handles: a good first guess
    for (int iteration = 0; iteration < 48; ++iteration) {
        const U err = x.value(u) - s;
        if (abs(err) <= tol) {
            return u;
        }
        if (err < zero) {
            lo = u;
        } else {
            hi = u;
        }
        const U d = x.slope(u);
        U next = (lo + hi) * from_double<U>(0.5);
        if (d > zero) {
            const U newton = u - err / d;
            if (newton > lo && newton < hi) {
                next = newton;
            }
        }
        if (!(hi > lo)) {
            return u;
        }
        u = next;
    }
    return u;
}

template <typename V>
V bezier_y(const bezier_segment<V>& seg, unit_t<V> u) noexcept {
    using U = unit_t<V>;
    const U one(1), three(3);
    const U v = one - u;
    const U b0 = v * v * v;
    const U b1 = three * v * v * u;
    const U b2 = three * v * u * u;
    const U b3 = u * u * u;
    return scale(seg.y0, b0) + scale(seg.y1, b1) + scale(seg.y2, b2) + scale(seg.y3, b3);
}

template <typename V>
V sample_bezier(const bezier_segment<V>& seg, unit_t<V> s) noexcept {
    using U = unit_t<V>;
    if (!(s > U(0))) {
        return seg.y0;
    }
    if (!(s < U(1))) {
        return seg.y3;
    }
    return bezier_y(seg, solve_bezier_u(seg, s));
}

#define KR_INSTANTIATE(V)                                                                          \
    template bezier_segment<V> make_bezier_segment(micros, V, micros, V, micros, V, micros, V) noexcept; \
    template unit_t<V> solve_bezier_u(const bezier_segment<V>&, unit_t<V>) noexcept;              \
    template V bezier_y(const bezier_segment<V>&, unit_t<V>) noexcept;                            \
    template V sample_bezier(const bezier_segment<V>&, unit_t<V>) noexcept;
KR_INSTANTIATE(float)
KR_INSTANTIATE(double)
KR_INSTANTIATE(q16_16)
#undef KR_INSTANTIATE

} // namespace kr::core
