#include "kr/core/curves/bezier.hpp"

#include "kr/core/number/wide_int.hpp"

#include <cfloat>
#include <type_traits>

namespace kr::core {
namespace {

// x(u) of a fixed-point segment for the solve, in 32-bit integers: x(u)/2 in power form,
// ((a·u + b)·u + c)·u, and x′(u)/4 = ((3a/2)·u + b)·u + c/2 — halved and quartered because
// x's own power-form coefficients reach −6 (x1 = 1, x2 = 0) where Q3.29 holds ±4. With
// 0 ≤ x1, x2 ≤ 1 (make_bezier_segment clamps the handles) x′ ≥ 0, and every coefficient and
// Horner partial sum stays within [−3, 3] (raw Q3.29). A Horner step is one signed × unsigned
// product (add_mul_high_rounded: u·8 is u in units of 2⁻³²), 3 for x and 2 for x′, against
// the Bernstein form's 16 rounded products.
struct fixed_x_curve {
    std::int32_t a, b, c;   // x(u)/2
    std::int32_t a3_2, c_2; // x′(u)/4: 3a/2 and c/2
    static constexpr std::int32_t one = std::int32_t{1} << 29;

    fixed_x_curve(std::int32_t x1, std::int32_t x2) noexcept {
        const std::int64_t cc = (3 * std::int64_t{x1} + 1) >> 1;                          // 3·x1 / 2
        const std::int64_t bb = (3 * (std::int64_t{x2} - 2 * std::int64_t{x1}) + 1) >> 1; // 3·(x2 − 2·x1) / 2
        const std::int64_t aa = (one >> 1) - bb - cc; // a + b + c = x(1)/2 = ½ exactly
        a = static_cast<std::int32_t>(aa);
        b = static_cast<std::int32_t>(bb);
        c = static_cast<std::int32_t>(cc);
        a3_2 = static_cast<std::int32_t>((3 * aa) >> 1);
        c_2 = static_cast<std::int32_t>(cc >> 1);
    }
    /// x(u) − s, raw Q3.29, for 0 ≤ u < 1 (u8 = u·8: u's raw value in units of 2⁻³²).
    [[nodiscard]] std::int32_t error(std::uint32_t u8, std::int32_t s) const noexcept {
        std::int32_t h = detail::add_mul_high_rounded(b, u8, a);
        h = detail::add_mul_high_rounded(c, u8, h);
        h = detail::add_mul_high_rounded(0, u8, h);
        return 2 * h - s;
    }
    /// x′(u)/4, raw Q3.29.
    [[nodiscard]] std::int32_t quarter_slope(std::uint32_t u8) const noexcept {
        const std::int32_t d = detail::add_mul_high_rounded(b, u8, a3_2);
        return detail::add_mul_high_rounded(c_2, u8, d);
    }
};

// One Newton step finishes the solve from a guess u with |x(u) − s| < e, x′(u) > 0.05 and a
// slope estimate w with |1 − x′(u)·w| < q: it leaves at most e·q + max|x″|/2·(20 e)² in x
// (|x″| ≤ 12 on a normalised curve) — 1.2e-14 for double (e = 1e-9, q = 1e-5), 1e-8 for float
// (e = 1e-6, q = 1e-2), within each type's solve tolerance.
template <typename U>
constexpr U one_step_error() {
    return sizeof(U) == sizeof(float) ? U(1e-6f) : U(1e-9);
}
template <typename U>
constexpr U one_step_slope_agreement() {
    return sizeof(U) == sizeof(float) ? U(1e-2f) : U(1e-5);
}
// A piece is certified — its samples take the step without checking — when 33 evenly spaced
// probes of it stay within these, a fifth of the limits above (the error of a polynomial
// through Chebyshev nodes is a smooth wave of five humps; the probes see each one).
template <typename U>
constexpr U certified_error() {
    return one_step_error<U>() / U(5);
}
template <typename U>
constexpr U certified_slope_agreement() {
    return one_step_slope_agreement<U>() / U(5);
}

template <typename U>
constexpr U solve_tolerance() {
    if constexpr (is_fixed_v<U>) {
        // x(u) is computed with three rounded products from rounded coefficients, a few LSB of
        // noise: a tolerance of 1 LSB is often never met, and the solve then spends its 48
        // iterations bisecting rounding noise. 8 LSB of the computed x (within 12 of the exact
        // one) is 2·10⁻⁸ of the segment's time: a fraction of a microsecond on any segment.
        return U::from_raw(8);
    } else if constexpr (sizeof(U) == sizeof(float)) {
        return U(1e-7f);
    } else {
        return U(1e-14);
    }
}

// u with x(u) = s by Newton's method safeguarded with bisection on a bracket (floating point,
// power form), from the first guess `u`. Used for the fitting nodes when a segment is made and
// for the samples the fast path does not take.
template <typename F, typename U>
[[gnu::noinline]] U solve_careful(const F& f, U s, U u) {
    const U tol = solve_tolerance<U>();
    U lo = U(0), hi = U(1);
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

// The guess for u(s) from piece k's inverse polynomial p at r ∈ [0, 1], with the residual
// x(u) − s and the slope estimate p′ ≈ 1/x′(u) the Newton step needs. Estrin's scheme: fewer
// dependent steps than Horner's.
template <typename U>
struct inverse_guess {
    U u;
    U err;
    U inv_slope;
};

template <typename F, typename U>
inline inverse_guess<U> evaluate_piece(const F& f, const bezier_inverse_table<U>& table, int k, U r, U s) {
    const U* c = table.coef[k];
    const U r2 = r * r;
    const U u = (c[0] + c[1] * r) + r2 * ((c[2] + c[3] * r) + c[4] * r2);
    const U dp = (c[1] + U(2) * c[2] * r) + r2 * (U(3) * c[3] + U(4) * c[4] * r);
    const U u2 = u * u;
    const U err = (f.cx * u - s) + u2 * (f.bx + f.ax * u);
    return {u, err, dp * static_cast<U>(bezier_inverse_table<U>::pieces)};
}

template <typename F, typename U>
inline bool one_step_suffices(const F& f, const inverse_guess<U>& g, U error, U agreement) {
    const U slope = f.cx + g.u * (f.bx2 + f.ax3 * g.u);
    return abs(g.err) < error && slope > U(0.05) && abs(U(1) - slope * g.inv_slope) < agreement;
}

// The inverse u(s) on each piece of s: the polynomial of degree inverse_degree through the
// exact roots at the piece's Chebyshev nodes (which keep the largest error near the smallest a
// polynomial of that degree can reach), fitted in double and stored in U; then each piece is
// probed in U for certification.
template <typename F, typename U>
void build_inverse(const F& f, bezier_inverse_table<U>& table) {
    using T = bezier_inverse_table<U>;
    constexpr int n = T::pieces;
    constexpr int m = T::degree + 1; // nodes per piece
    table.checked_pieces = 0;
    if constexpr (n > 0) {
        struct {
            double ax, bx, cx;
        } const g{static_cast<double>(f.ax), static_cast<double>(f.bx), static_cast<double>(f.cx)};
        // (1 − cos((2j + 1)π/10))/2: the Chebyshev nodes of degree 4, mapped to [0, 1].
        static_assert(m == 5, "the nodes below are for degree 4");
        constexpr double node[m] = {0.024471741852423234, 0.20610737385376343, 0.5, 0.7938926261462365,
                                    0.9755282581475768};
        double u_start = 0;
        for (int k = 0; k < n; ++k) {
            const double u_end = k + 1 == n ? 1.0 : solve_careful(g, (k + 1.0) / n, u_start);
            // Newton's divided differences through (node, u), then the power form in r.
            double dd[m];
            double guess = u_start;
            for (int j = 0; j < m; ++j) {
                dd[j] = guess = solve_careful(g, (k + node[j]) / n, guess);
            }
            for (int level = 1; level < m; ++level) {
                for (int j = m - 1; j >= level; --j) {
                    dd[j] = (dd[j] - dd[j - 1]) / (node[j] - node[j - level]);
                }
            }
            double power[m] = {};
            for (int j = m - 1; j >= 0; --j) { // power ← power·(r − node_j) + dd_j
                for (int i = m - 1; i > 0; --i) {
                    power[i] = power[i - 1] - power[i] * node[j];
                }
                power[0] = dd[j] - power[0] * node[j];
            }
            for (int i = 0; i < m; ++i) {
                table.coef[k][i] = static_cast<U>(power[i]);
            }
            // Certified: x′ ≥ 0.05 all over the piece (x′ is a quadratic in u: its least value
            // is at an end or at its vertex) and every probe within the certified limits.
            const auto slope_at = [&g](double u) { return (3 * g.ax * u + 2 * g.bx) * u + g.cx; };
            double least = slope_at(u_start) < slope_at(u_end) ? slope_at(u_start) : slope_at(u_end);
            if (g.ax != 0) {
                const double vertex = -g.bx / (3 * g.ax);
                if (vertex > u_start && vertex < u_end && slope_at(vertex) < least) {
                    least = slope_at(vertex);
                }
            }
            bool certified = least >= 0.05;
            for (int probe = 0; probe <= 32 && certified; ++probe) {
                const U r = static_cast<U>(probe) / U(32);
                const U sk = (static_cast<U>(k) + r) / static_cast<U>(n);
                certified = one_step_suffices(f, evaluate_piece(f, table, k, r, sk), certified_error<U>(),
                                              certified_slope_agreement<U>());
            }
            if (!certified) {
                table.checked_pieces |= std::uint64_t{1} << k;
            }
            u_start = u_end;
        }
    }
}

// The solve for s ∈ (0, 1): the piece's guess and one Newton step — unchecked on a certified
// piece, checked on the others — or else (and without a table) the careful solver. What the caller wants (u, or y at
// u) comes from at_guess (given the guess, to take the step itself) or at_root (given u).
template <typename F, typename U, typename AtGuess, typename AtRoot>
inline auto solve_fast(const F& f, U s, AtGuess at_guess, AtRoot at_root) {
    constexpr int n = bezier_inverse_table<U>::pieces;
    if constexpr (n > 0) {
        if (f.inverse == nullptr) {
            return at_root(solve_careful(f, s, s)); // x(u) ≈ u for the default one-third handles
        }
        const bezier_inverse_table<U>& table = *f.inverse;
        static_assert((n & (n - 1)) == 0 && n <= 64, "pieces: a power of two, one bit each in checked_pieces");
        // The rounding below needs arithmetic in the type's own precision (not x87's).
        static_assert(FLT_EVAL_METHOD == 0, "floating point must evaluate in its own precision");
        const U scaled = s * static_cast<U>(n); // in (0, n)
        // The piece k and the place r in it without a float-to-int round trip on the way to
        // the table: adding 1.5·2^52 (2^23 in float) rounds to an integer held in the low
        // mantissa bits. Rounding scaled − ½ gives floor(scaled) — at an exact piece
        // boundary possibly the piece below, at r = 1, where its polynomial is as good.
        constexpr U magic = sizeof(U) == sizeof(float) ? U(12582912.0f) : U(6755399441055744.0);
        const U rounded = (scaled - U(0.5)) + magic;
        using bits_t = std::conditional_t<sizeof(U) == sizeof(float), std::uint32_t, std::uint64_t>;
        bits_t bits;
        __builtin_memcpy(&bits, &rounded, sizeof bits);
        const int k = static_cast<int>(bits & bits_t{n - 1});
        const U r = scaled - (rounded - magic);
        const inverse_guess<U> g = evaluate_piece(f, table, k, r, s);
        if (((table.checked_pieces >> k) & 1u) == 0 ||
            one_step_suffices(f, g, one_step_error<U>(), one_step_slope_agreement<U>())) {
            return at_guess(g);
        }
        return at_root(solve_careful(f, s, g.u > U(0) && g.u < U(1) ? g.u : s));
    } else {
        return at_root(solve_careful(f, s, s)); // x(u) ≈ u for the default one-third handles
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
        f.ax3 = U(3) * f.ax;
        f.bx2 = U(2) * f.bx;
        f.cy = V(3) * (seg.y1 - seg.y0);
        f.by = V(3) * (seg.y2 - seg.y1) - f.cy;
        f.ay = seg.y3 - seg.y0 - f.cy - f.by;
        f.ay3 = V(3) * f.ay;
        f.by2 = V(2) * f.by;
    }
    return seg;
}

template <typename V>
void attach_bezier_inverse(bezier_segment<V>& seg, bezier_inverse_table<unit_t<V>>& table) noexcept {
    if constexpr (bezier_has_tables<V>) {
        build_inverse(seg.fast, table);
        seg.fast.inverse = &table;
    }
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
        return solve_fast(
            seg.fast, s, [](const inverse_guess<U>& g) { return g.u - g.err * g.inv_slope; }, [](U u) { return u; });
    } else {
        // Newton's method safeguarded by bisection on the bracket [lo, hi], in 32-bit integers;
        // each step's quotient err/x′ is one 64-by-32-bit division (about 200 instructions on
        // a Cortex-M0, which divides nothing in hardware).
        const std::int32_t tol = solve_tolerance<U>().raw();
        constexpr std::int32_t one_raw = fixed_x_curve::one;
        const fixed_x_curve x(seg.x1.raw(), seg.x2.raw());
        const std::int32_t target = s.raw();
        std::int32_t lo = 0, hi = one_raw;
        std::int32_t u = target; // x(u) ≈ u for the default one-third handles: a good first guess
        for (int iteration = 0; iteration < 48; ++iteration) {
            // u < 1 here (lo < u < hi ≤ 1), so u·8 fits 32 bits.
            const auto u8 = static_cast<std::uint32_t>(u) << 3;
            const std::int32_t err = x.error(u8, target);
            if ((err < 0 ? -err : err) <= tol) {
                break;
            }
            (err < 0 ? lo : hi) = u;
            if (hi - lo <= 1) {
                break;
            }
            std::int32_t next = lo + ((hi - lo) >> 1);
            const std::int32_t d = x.quarter_slope(u8);
            if (d > 0) {
                // Δu = err / x′ = err / (4·d): raw, |err|·2²⁹ / (4·d). A quotient of 1 or more
                // (or one that overflows) leaves the bracket: bisect instead.
                const std::uint32_t magnitude = static_cast<std::uint32_t>(err < 0 ? -err : err);
                const detail::udiv_result q =
                    detail::udiv64_32(static_cast<std::uint64_t>(magnitude) << 27, static_cast<std::uint32_t>(d));
                if (!q.overflow && q.quotient < static_cast<std::uint32_t>(one_raw)) {
                    const std::int32_t step = static_cast<std::int32_t>(q.quotient);
                    const std::int32_t newton = err < 0 ? u + step : u - step;
                    if (newton > lo && newton < hi) {
                        next = newton;
                    }
                }
            }
            u = next;
        }
        return U::from_raw(u);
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
    if constexpr (!is_fixed_v<V>) {
        const auto& f = seg.fast;
        // y at the Newton step's u from y and y′ at the guess, evaluated alongside the step.
        // The step δ is below 2e-8 (double; 2e-5 float), so the dropped y″·δ²/2 is under
        // 1e-15 (1e-9) of the control points' spread in value.
        const auto at_guess = [&seg, &f](const inverse_guess<U>& g) {
            const U u = g.u, u2 = u * u; // Estrin's scheme again
            const V y = (seg.y0 + f.cy * u) + u2 * (f.by + f.ay * u);
            const V dy = (f.cy + f.by2 * u) + f.ay3 * u2;
            return y - (dy * g.inv_slope) * g.err;
        };
        return solve_fast(f, s, at_guess, [&seg](U u) { return bezier_y(seg, u); });
    } else {
        return bezier_y(seg, solve_bezier_u(seg, s));
    }
}

#define KR_INSTANTIATE(V)                                                                                              \
    template bezier_segment<V> make_bezier_segment(micros, V, micros, V, micros, V, micros, V) noexcept;               \
    template void attach_bezier_inverse(bezier_segment<V>&, bezier_inverse_table<unit_t<V>>&) noexcept;                \
    template unit_t<V> solve_bezier_u(const bezier_segment<V>&, unit_t<V>) noexcept;                                   \
    template V bezier_y(const bezier_segment<V>&, unit_t<V>) noexcept;                                                 \
    template V sample_bezier(const bezier_segment<V>&, unit_t<V>) noexcept;
KR_INSTANTIATE(float)
KR_INSTANTIATE(double)
KR_INSTANTIATE(q16_16)
#undef KR_INSTANTIATE

} // namespace kr::core
