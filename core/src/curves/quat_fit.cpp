#include "kr/core/curves/quat_fit.hpp"

#include "chebyshev.hpp"
#include "kr/core/curves/slerp.hpp"
#include "kr/core/number/q29_multiply.hpp"

namespace kr::core {
namespace {

using dquat = quat<double>;

template <typename U>
dquat to_dquat(quat<U> q) {
    return {to_double(q.w), to_double(q.x), to_double(q.y), to_double(q.z)};
}

// The exact pyramid in double at a real time t (the fit's nodes fall between microseconds).
struct pyramid {
    dquat q[4];
    double t[4];

    dquat at(double time) const {
        auto along = [&](dquat a, dquat b, double ta, double tb) { return slerp(a, b, (time - ta) / (tb - ta)); };
        const dquat a1 = along(q[0], q[1], t[0], t[1]);
        const dquat a2 = along(q[1], q[2], t[1], t[2]);
        const dquat a3 = along(q[2], q[3], t[2], t[3]);
        const dquat b1 = along(a1, a2, t[0], t[2]);
        const dquat b2 = along(a2, a3, t[1], t[3]);
        return normalized(along(b1, b2, t[1], t[2]));
    }
};

// The exact slerp in double between two keys at times t1, t2 (the short arc, as the sampler's).
struct arc {
    dquat a, b;
    double t1, t2;

    dquat at(double time) const { return slerp(a, b, (time - t1) / (t2 - t1)); }
};

double rotation_angle(dquat a, dquat b) {
    const dquat d = conjugate(a) * b;
    const double w = d.w < 0 ? -d.w : d.w;
    return 2 * atan2(hypot(d.x, d.y, d.z), w);
}

} // namespace

using detail::halves;
using detail::mul_q29;
using detail::q29_halves;

template <typename U>
quat<U> evaluate_quat_fit(const quat_fit<U>& fit, int piece, U u) noexcept {
    constexpr int d = quat_fit<U>::degree;
    if constexpr (is_fixed_v<U>) {
        static_assert(U::frac_bits == 29, "the fixed-point fit is written for Q3.29");
        std::int32_t c[4];
        const q29_halves uh = halves(u.raw());
        // Unrolled: the loops' own counting and indexing cost a Cortex-M0 a sixth of the sample.
#pragma GCC unroll 4
        for (int k = 0; k < 4; ++k) {
            const U* a = fit.coef[piece][k];
            std::int32_t r = a[d].raw();
#pragma GCC unroll 4
            for (int j = d - 1; j >= 0; --j) {
                r = mul_q29(halves(r), uh) + a[j].raw();
            }
            c[k] = r;
        }
        // One Newton step of 1/√n² from 1: (3 − n²)/2.
        const std::int32_t n2 = mul_q29(c[0], c[0]) + mul_q29(c[1], c[1]) + mul_q29(c[2], c[2]) + mul_q29(c[3], c[3]);
        const q29_halves scale = halves((3 * U::one_raw - n2) / 2);
        return {U::from_raw(mul_q29(halves(c[0]), scale)), U::from_raw(mul_q29(halves(c[1]), scale)),
                U::from_raw(mul_q29(halves(c[2]), scale)), U::from_raw(mul_q29(halves(c[3]), scale))};
    } else {
        U c[4];
        for (int k = 0; k < 4; ++k) {
            const U* a = fit.coef[piece][k];
            U r = a[d];
            for (int j = d - 1; j >= 0; --j) {
                r = r * u + a[j];
            }
            c[k] = r;
        }
        const quat<U> q{c[0], c[1], c[2], c[3]};
        const U scale = (U(3) - norm_squared(q)) * U(0.5);
        return q * scale;
    }
}

template <typename U>
quat<U> sample_quat_fit(const quat_fit<U>& fit, micros elapsed, micros span) noexcept {
    constexpr int pieces = quat_fit<U>::pieces;
    if constexpr (is_fixed_v<U>) {
        // x = pieces·elapsed/span in Q29, below pieces·2^29 = 2^31: the piece is its whole part,
        // u = 2·frac − 1.
        static_assert(pieces == 4, "x's whole part is its top two bits");
        if (fit.ratio_scale != 0) {
            return sample_quat_fit_prepared(fit, static_cast<std::uint32_t>(elapsed)); // span < 2^31 µs
        }
        const auto x = static_cast<std::uint32_t>(detail::muldiv_round(U::one_raw, elapsed * pieces, span));
        const int piece = static_cast<int>(x >> 29) < pieces ? static_cast<int>(x >> 29) : pieces - 1;
        const std::uint32_t frac = x - (static_cast<std::uint32_t>(piece) << 29);
        return evaluate_quat_fit(fit, piece, U::from_raw(static_cast<std::int32_t>(frac << 1) - U::one_raw));
    } else {
        // In U itself: float on an FPU that has no double (Cortex-M4F).
        const U x = static_cast<U>(elapsed) * static_cast<U>(pieces) / static_cast<U>(span);
        int piece = static_cast<int>(x);
        piece = piece < pieces ? piece : pieces - 1;
        return evaluate_quat_fit(fit, piece, U(2) * (x - static_cast<U>(piece)) - U(1));
    }
}

namespace {

// Fits `curve` (at(time) in double, µs) on [t1, t2], starting at q1, and certifies the fit in U
// (quat_fit.hpp); not valid if it does not certify.
template <typename U, typename Curve>
quat_fit<U> fit_quat_curve(const Curve& curve, quat<U> q1, micros t1, micros t2) noexcept {
    if constexpr (!quat_fit_traits<U>::enabled) {
        return {};
    }
    constexpr int d = quat_fit<U>::degree;
    constexpr int pieces = quat_fit<U>::pieces;
    constexpr int nodes = d + 1;
    constexpr int checks = 8 * nodes + 1;
    const double span = static_cast<double>(t2 - t1);
    auto time_of = [&](int piece, double u) { return static_cast<double>(t1) + span * (piece + (u + 1) / 2) / pieces; };

    quat_fit<U> fit;
    // Which of ±q the fit follows: continuous from the segment's first key on.
    dquat previous = to_dquat(q1);
    for (int p = 0; p < pieces; ++p) {
        // The pyramid at the Chebyshev nodes u_k = cos(π(k + ½)/n), in increasing u.
        dquat value[nodes];
        double node[nodes];
        previous = [&] {
            dquat start = curve.at(time_of(p, -1));
            return dot(start, previous) < 0 ? -start : start;
        }();
        for (int k = 0; k < nodes; ++k) {
            node[k] = detail::chebyshev_node(k, nodes);
            dquat v = curve.at(time_of(p, node[k]));
            if (dot(v, previous) < 0) {
                v = -v;
            }
            value[k] = previous = v;
        }
        for (int comp = 0; comp < 4; ++comp) {
            auto component = [&](const dquat& q) { return comp == 0 ? q.w : comp == 1 ? q.x : comp == 2 ? q.y : q.z; };
            double at_nodes[nodes], mono[nodes];
            for (int k = 0; k < nodes; ++k) {
                at_nodes[k] = component(value[k]);
            }
            detail::chebyshev_interpolant(at_nodes, nodes, mono);
            double reach = 0; // Σ|c_i| bounds every Horner partial sum for |u| ≤ 1
            for (int i = 0; i < nodes; ++i) {
                reach += mono[i] < 0 ? -mono[i] : mono[i];
                fit.coef[p][comp][i] = from_double<U>(mono[i]);
            }
            if constexpr (is_fixed_v<U>) {
                // Q3.29 holds ±4: every partial sum, and its products with u, inside ±3.5.
                if (!(reach < 3.5)) {
                    return quat_fit<U>{};
                }
            }
        }
    }
    if constexpr (is_fixed_v<U>) {
        // The time ratio (quat_fit.hpp), as fit_segment prepares a scalar fit's: span·2^shift in
        // (2^31, 2^32], scale = ⌊2^(63 − shift)/span⌋ < 2^32 (udiv64_32: no 64-bit division).
        static_assert(pieces == 4, "elapsed/span in Q31 is the piece's ratio in Q29");
        const auto span_us = static_cast<std::uint64_t>(t2 - t1);
        if (span_us >= 2 && span_us < (std::uint64_t{1} << 31)) {
            int shift = 0;
            while ((span_us << (shift + 1)) <= (std::uint64_t{1} << 32)) {
                ++shift;
            }
            const detail::udiv_result q =
                detail::udiv64_32(std::uint64_t{1} << (63 - shift), static_cast<std::uint32_t>(span_us));
            if (!q.overflow) {
                fit.ratio_shift = static_cast<std::uint8_t>(shift);
                fit.ratio_scale = q.quotient;
            }
        }
    }
    // Certify: the fit as the sampler evaluates it, in U, against the pyramid.
    for (int p = 0; p < pieces; ++p) {
        for (int i = 0; i < checks; ++i) {
            const double u = -1 + 2.0 * i / (checks - 1);
            const dquat got = to_dquat(evaluate_quat_fit(fit, p, from_double<U>(u)));
            const dquat want = curve.at(time_of(p, u));
            if (!(rotation_angle(got, want) <= quat_fit_traits<U>::tolerance_rad) ||
                !(hypot(got.w, got.x, got.y, got.z) > 0.999 && hypot(got.w, got.x, got.y, got.z) < 1.001)) {
                return quat_fit<U>{};
            }
        }
    }
    fit.valid = true;
    return fit;
}

} // namespace

template <typename U>
quat_fit<U> make_quat_fit(quat<U> q0, quat<U> q1, quat<U> q2, quat<U> q3, micros t0, micros t1, micros t2,
                          micros t3) noexcept {
    const pyramid curve{
        {to_dquat(q0), to_dquat(q1), to_dquat(q2), to_dquat(q3)},
        {static_cast<double>(t0), static_cast<double>(t1), static_cast<double>(t2), static_cast<double>(t3)}};
    return fit_quat_curve(curve, q1, t1, t2);
}

template <typename U>
quat_fit<U> make_slerp_fit(quat<U> q1, quat<U> q2, micros t1, micros t2) noexcept {
    const arc curve{to_dquat(q1), to_dquat(q2), static_cast<double>(t1), static_cast<double>(t2)};
    return fit_quat_curve(curve, q1, t1, t2);
}

#define KR_INSTANTIATE(U)                                                                                              \
    template quat_fit<U> make_quat_fit(quat<U>, quat<U>, quat<U>, quat<U>, micros, micros, micros, micros) noexcept;   \
    template quat_fit<U> make_slerp_fit(quat<U>, quat<U>, micros, micros) noexcept;                                    \
    template quat<U> sample_quat_fit(const quat_fit<U>&, micros, micros) noexcept;                                     \
    template quat<U> evaluate_quat_fit(const quat_fit<U>&, int, U) noexcept;
KR_INSTANTIATE(float)
KR_INSTANTIATE(double)
KR_INSTANTIATE(q3_29)
#undef KR_INSTANTIATE

} // namespace kr::core
