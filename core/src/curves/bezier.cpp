#include "kr/core/curves/bezier.hpp"

namespace kr::core {
namespace {

template <typename U>
struct x_curve {
    U x1;
    U x2;
    // Bernstein form (fixed point), whose terms all stay within Q3.29's range.
    U value(U u) const {
        const U one(1), three(3);
        const U v = one - u;
        return three * (v * v * u * x1 + v * u * u * x2) + u * u * u;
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
    if constexpr (!is_fixed_v<V>) {
        auto& f = seg.fast;
        f.cx = U(3) * seg.x1;
        f.bx = U(3) * (seg.x2 - seg.x1) - f.cx;
        f.ax = U(1) - f.cx - f.bx;
        f.cy = V(3) * (seg.y1 - seg.y0);
        f.by = V(3) * (seg.y2 - seg.y1) - f.cy;
        f.ay = seg.y3 - seg.y0 - f.cy - f.by;
        for (int k = 0; k <= 16; ++k) {
            const U u = static_cast<U>(k) / U(16);
            f.x_at[k] = k == 16 ? U(1) : ((f.ax * u + f.bx) * u + f.cx) * u;
        }
        for (int k = 0; k < 16; ++k) {
            const U w = f.x_at[k + 1] - f.x_at[k];
            f.inv_width[k] = w > U(0) ? U(1) / w : U(0);
        }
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
    const U tol = solve_tolerance<U>();
    if constexpr (!is_fixed_v<U>) {
        // Which sixteenth of the curve holds s (four comparisons): x(k/16) ≤ s < x((k+1)/16).
        const auto& f = seg.fast;
        int k = s < f.x_at[8] ? 0 : 8;
        k += s < f.x_at[k + 4] ? 0 : 4;
        k += s < f.x_at[k + 2] ? 0 : 2;
        k += s < f.x_at[k + 1] ? 0 : 1;
        U lo = static_cast<U>(k) * U(0.0625);
        U hi = lo + U(0.0625);
        U u = lo + U(0.0625) * (s - f.x_at[k]) * f.inv_width[k];
        auto x_of = [&](U v) { return ((f.ax * v + f.bx) * v + f.cx) * v; };
        auto slope_of = [&](U v) { return (U(3) * f.ax * v + U(2) * f.bx) * v + f.cx; };
        // From a guess this close (error ~1e-3 of u), two Halley steps (cubic convergence) reach
        // full precision wherever the slope is not ~0; they run without branches. Check the
        // result, and fall back to the bracketed Newton loop if it is not there.
        U fast = u;
        for (int step = 0; step < 2; ++step) {
            const U e = x_of(fast) - s;
            const U d = slope_of(fast);
            const U dd = U(6) * f.ax * fast + U(2) * f.bx;
            const U denominator = U(2) * d * d - e * dd;
            fast = fast - (denominator > U(0) ? U(2) * e * d / denominator : U(0));
        }
        if (fast > lo && fast < hi && abs(x_of(fast) - s) <= tol) {
            return fast;
        }
        for (int iteration = 0; iteration < 60; ++iteration) {
            const U err = x_of(u) - s;
            if (abs(err) <= tol) {
                break;
            }
            (err < zero ? lo : hi) = u;
            const U d = slope_of(u);
            const U newton = d > zero ? u - err / d : lo;
            // Stay inside the bracket: where x′ ≈ 0 (a flat handle) bisect instead.
            u = (newton > lo && newton < hi) ? newton : (lo + hi) * U(0.5);
            if (!(hi > lo)) {
                break;
            }
        }
        return u;
    }
    const x_curve<U> x{seg.x1, seg.x2};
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
    if constexpr (!is_fixed_v<V>) {
        const auto& f = seg.fast;
        return seg.y0 + ((f.ay * u + f.by) * u + f.cy) * u;
    }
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
