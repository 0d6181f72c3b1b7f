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

// u with x(u) = s by Newton's method safeguarded with bisection on a bracket (floating point,
// power form). Used once per piece end when a segment is made, and for the careful pieces.
template <typename F, typename U>
U solve_careful(const F& f, U s) {
    const U tol = solve_tolerance<U>();
    U lo = U(0), hi = U(1), u = s;
    for (int iteration = 0; iteration < 100; ++iteration) {
        const U err = ((f.ax * u + f.bx) * u + f.cx) * u - s;
        if (abs(err) <= tol) {
            break;
        }
        (err < U(0) ? lo : hi) = u;
        const U d = (U(3) * f.ax * u + U(2) * f.bx) * u + f.cx;
        const U newton = d > U(0) ? u - err / d : lo;
        // Stay inside the bracket: where x′ ≈ 0 (a flat handle) bisect instead.
        u = (newton > lo && newton < hi) ? newton : (lo + hi) * U(0.5);
        if (!(hi > lo)) {
            break;
        }
    }
    return u;
}

// The inverse u(s) on each piece of s: exact roots (bracketed solver) and slopes du/ds at the
// piece ends, then the cubic Hermite polynomial through them. Pieces touching a point where
// x′ < 0.05 (the inverse is nearly vertical there) are marked careful.
template <typename F>
void build_inverse(F& f) {
    using U = decltype(f.ax);
    constexpr int n = F::pieces;
    if constexpr (n > 0) {
        U u_at[n + 1];
        U du_ds[n + 1];
        for (int k = 0; k <= n; ++k) {
            const U sk = static_cast<U>(k) / static_cast<U>(n);
            u_at[k] = k == 0 ? U(0) : (k == n ? U(1) : solve_careful(f, sk));
            const U slope = (U(3) * f.ax * u_at[k] + U(2) * f.bx) * u_at[k] + f.cx;
            const bool steep = !(slope > U(0.05));
            du_ds[k] = steep ? U(0) : U(1) / slope;
            if (steep) {
                f.careful_pieces |= (k > 0 ? std::uint64_t{1} << (k - 1) : 0u) | (k < n ? std::uint64_t{1} << k : 0u);
            }
        }
        const U h = U(1) / static_cast<U>(n);
        for (int k = 0; k < n; ++k) {
            const U p0 = u_at[k], p1 = u_at[k + 1], m0 = du_ds[k] * h, m1 = du_ds[k + 1] * h;
            f.inverse[k][0] = p0;
            f.inverse[k][1] = m0;
            f.inverse[k][2] = U(3) * (p1 - p0) - U(2) * m0 - m1;
            f.inverse[k][3] = U(2) * (p0 - p1) + m0 + m1;
        }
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
    // Blender's correction (BKE_fcurve_correct_bezpart): a handle longer in time than the
    // segment is scaled toward its key to the segment's length, each handle on its own. With
    // both control points' times inside [t0, t1], x(u) cannot turn back.
    V d1 = out_dv, d2 = in_dv;
    micros l1 = h1, l2 = h2;
    if (h1 > len) {
        d1 = scale(out_dv, unit_ratio<U>(len, h1));
        l1 = len;
    }
    if (h2 > len) {
        d2 = scale(in_dv, unit_ratio<U>(len, h2));
        l2 = len;
    }
    seg.x1 = unit_ratio<U>(l1, len);
    seg.x2 = U(1) - unit_ratio<U>(l2, len);
    seg.y1 = v0 + d1;
    seg.y2 = v1 + d2;
    if constexpr (!is_fixed_v<V>) {
        auto& f = seg.fast;
        f.cx = U(3) * seg.x1;
        f.bx = U(3) * (seg.x2 - seg.x1) - f.cx;
        f.ax = U(1) - f.cx - f.bx;
        f.cy = V(3) * (seg.y1 - seg.y0);
        f.by = V(3) * (seg.y2 - seg.y1) - f.cy;
        f.ay = seg.y3 - seg.y0 - f.cy - f.by;
        build_inverse(f);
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
    if constexpr (!is_fixed_v<U>) {
        const auto& f = seg.fast;
        constexpr int n = bezier_fast_form<V>::pieces;
        if constexpr (n > 0) {
            const U scaled = s * static_cast<U>(n);
            int k = static_cast<int>(scaled);
            k = k < n ? k : n - 1;
            if (((f.careful_pieces >> k) & 1u) == 0) {
                // The piece's inverse cubic (within ~1e-10 of the root), then one Newton step. A
                // guess that is off by more than expected takes the careful path.
                const U r = scaled - static_cast<U>(k);
                const U* c = f.inverse[k];
                const U u0 = ((c[3] * r + c[2]) * r + c[1]) * r + c[0];
                const U err = ((f.ax * u0 + f.bx) * u0 + f.cx) * u0 - s;
                if (abs(err) < U(1e-9)) {
                    // The usual case. The cubic's own derivative is du/ds = 1/x′(u) to ~1e-5,
                    // so this Newton step needs no division and leaves ~1e-5 of a ~1e-10 error.
                    const U du_ds = (c[1] + r * (U(2) * c[2] + U(3) * c[3] * r)) * static_cast<U>(n);
                    return u0 - err * du_ds;
                }
                const U d = (U(3) * f.ax * u0 + U(2) * f.bx) * u0 + f.cx;
                if (abs(err) < U(1e-5) && d > U(0.01)) {
                    U u1 = u0 - err / d;
                    if constexpr (sizeof(U) > sizeof(float)) {
                        // Double wants ~1e-14: a guess this far off also gets a chord step (the
                        // slope barely changed).
                        const U err1 = ((f.ax * u1 + f.bx) * u1 + f.cx) * u1 - s;
                        if (abs(err1) > solve_tolerance<U>()) {
                            u1 -= err1 / d;
                        }
                    }
                    return u1;
                }
            }
        }
        return solve_careful(f, s);
    } else {
        const U tol = solve_tolerance<U>();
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
