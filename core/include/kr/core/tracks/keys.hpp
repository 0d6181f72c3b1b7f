// Keyframes as tracks store them: plain structs in caller-owned arrays (a loader's vectors on a
// PC, constant arrays in flash on a microcontroller). A key's `mode` and its per-mode data
// describe the segment that STARTS at that key; the last key's mode is unused.
#pragma once

#include <cstdint>
#include <type_traits>

#include "kr/core/curves/bezier.hpp"
#include "kr/core/curves/easing.hpp"
#include "kr/core/curves/interp.hpp"
#include "kr/core/curves/quat_fit.hpp"
#include "kr/core/curves/scalar_fit.hpp"
#include "kr/core/curves/slerp.hpp"
#include "kr/core/geometry/quat.hpp"
#include "kr/core/number/numeric.hpp"

namespace kr::core {

/// The width of sample_clip's fast-path times: 64 bits where registers are that wide, 32 bits on
/// a 32-bit processor, where a 64-bit subtraction and comparison per sample cost the registers
/// the loop needs (two spill on a Cortex-M0). 32-bit fast times are exact only while a key and
/// the sample time are less than 2^31 µs apart, so there the fast path takes only tracks whose
/// keys all lie in [0, fast_time_window) — the first 35 min 47 s of show time — and samples
/// them at the time clamped into that window, which changes nothing for a track that holds its
/// end values (clip.cpp). Other tracks take the general path, at full 64-bit time.
using fast_time = std::conditional_t<(sizeof(void*) >= 8), std::uint64_t, std::uint32_t>;
inline constexpr bool fast_time_is_narrow = sizeof(fast_time) < sizeof(micros);
inline constexpr micros fast_time_window = fast_time_is_narrow ? micros{1} << 31 : INT64_MAX;
/// fast_span of a track's last key: its value holds from its time on. With 32-bit times every
/// elapsed time of a key in the window is below 2^31, and every time before the key wraps to
/// 2^31 or more, so 2^31 is the span that holds.
inline constexpr fast_time fast_span_end = fast_time_is_narrow ? fast_time{1} << 31 : static_cast<fast_time>(INT64_MAX);
/// A segment's span (next.t − t > 0) as a fast_span: below fast_span_end, so that it never
/// reads as a last key. Clamping changes nothing where the fast path runs (its spans are
/// shorter); beyond it marks only that the time lies past the span.
[[nodiscard]] constexpr fast_time fast_span_of(micros span) noexcept {
    return span < static_cast<micros>(fast_span_end) ? static_cast<fast_time>(span) : fast_span_end - 1;
}

/// A scalar key: what every sample reads (40 bytes for double, 32 for float, so forward playback
/// touches few cache lines). How a non-linear segment is shaped lives beside it in a scalar_shape.
template <typename V>
struct scalar_key {
    micros t = 0;
    /// How long after t the value is v + (t − t_key)·slope — the fast path of forward playback,
    /// filled by prepare_scalar_keys: the segment's length for a linear or a step segment (a
    /// step's slope is 0; fast_span_of clamps it), 0 for every other mode (no fast path), and
    /// fast_span_end for the last key (it holds: slope 0).
    fast_time fast_span = 0;
    V v{};
    /// (v_next − v)/(t_next − t) per µs for a linear segment, filled by prepare_scalar_keys: one
    /// key read, no division. Fixed point keeps it scaled, as the raw dv·2^32/(span·2^slope_shift),
    /// and samples v + the high word of (elapsed << slope_shift)·slope — within 1 LSB of the exact
    /// line — with one 32 × 32-bit product, not a 64-bit division (see fixed_line_slope).
    V slope{};
    interp mode = interp::linear;
    /// Fixed point: slope's scale (above), or one of the markers below (≥ fixed_marker_first).
    std::uint8_t slope_shift = 0;
    /// Fixed point: the segment's certified fit (scalar_fit.hpp), if it has one.
    [[no_unique_address]] scalar_fit_link<V> fit{};
};

/// slope_shift markers of fixed-point keys, for the fast path (its span is fast_span):
/// A line too long for a prepared slope (a span beyond 2^31 µs): interpolated exactly per sample.
inline constexpr std::uint8_t fixed_line_unprepared = 255;
/// A nearest segment: the key's value, then the next key's from half the span on.
inline constexpr std::uint8_t fixed_nearest = 254;
/// A fitted segment (Bézier, ease or Catmull–Rom): its fit, where the piece is certified.
inline constexpr std::uint8_t fixed_fitted = 253;
inline constexpr std::uint8_t fixed_marker_first = 253;

namespace detail {

/// The prepared slope of a fixed-point line rising dv (raw) over span µs, for fixed_line_at:
/// the shift that brings span into [2^31, 2^32) and round(dv·2^32 / (span·2^shift)), which fits
/// 31 bits when |dv| < 2^30 (a change of up to 16384 in Q16.16; beyond, or for a span of 2^31 µs
/// or more, the line is not prepared and interpolates exactly). Uses udiv64_32 only (no 64-bit
/// division on the M0).
struct fixed_slope {
    std::int32_t slope;
    std::uint8_t shift;
};
constexpr fixed_slope fixed_line_slope(std::int64_t dv, micros span) noexcept {
    if (span <= 0 || span >= (micros{1} << 31) || dv >= (std::int64_t{1} << 30) || dv <= -(std::int64_t{1} << 30)) {
        return {0, fixed_line_unprepared};
    }
    std::uint8_t shift = 0;
    while ((static_cast<std::uint64_t>(span) << (shift + 1)) < (std::uint64_t{1} << 32)) {
        ++shift;
    }
    if (dv == 0) {
        return {0, shift};
    }
    const std::uint64_t mag = dv < 0 ? static_cast<std::uint64_t>(-dv) : static_cast<std::uint64_t>(dv);
    const auto den = static_cast<std::uint32_t>(static_cast<std::uint64_t>(span) << shift);
    const udiv_result q = udiv64_32((mag << 32) + den / 2, den);
    const auto m = static_cast<std::int32_t>(q.quotient); // < 2·|dv| < 2^31
    return {dv < 0 ? -m : m, shift};
}

/// v + round(elapsed·dv/span) for a prepared line (0 ≤ elapsed < span): the high word of
/// (elapsed << shift)·slope, rounded half up — one 32 × 32 → 64-bit product (four 16-bit ones on
/// the M0), within 1 LSB of the exact line. The product is signed (add_mul_high_rounded), which
/// is cheaper than taking the slope's magnitude and negating.
///
/// It needs no saturation: the slope m = round(|dv|·2^32/den), den = span << shift ≥ 2^31, and
/// x = elapsed << shift < den give x·m/2^32 < |dv|·(den − 1)/den + 1/2 ≤ |dv| + 1/2, so the
/// rounded delta is at most |dv| either way and v + delta lies between the two keys' values.
[[gnu::always_inline]] constexpr std::int32_t fixed_line_at(std::int32_t v, std::int32_t slope, std::uint8_t shift,
                                                            std::uint32_t elapsed) noexcept {
    if (slope == 0) {
        return v; // a hold (a step, or a line that does not change): no product
    }
    return add_mul_high_rounded(v, elapsed << shift, slope);
}

} // namespace detail

/// The shape data of the segment starting at a key, in an array parallel to the keys: Bézier
/// handles relative to the key (in_dt ≤ 0 ≤ out_dt in µs, dv in values), the easing, and the
/// prepared Bézier segment.
template <typename V>
struct scalar_shape {
    micros in_dt = 0;
    V in_dv{};
    micros out_dt = 0;
    V out_dv{};
    ease_spec<unit_t<V>> ease{};
    /// The Bézier segment to the next key (mode bezier), filled by prepare_scalar_keys.
    bezier_segment<V> bez{};
};

/// How many of the keys start a segment of `mode` (the last key starts none): the Bézier inverse
/// tables prepare_scalar_keys can use, the Catmull–Rom fits prepare_quat_keys can.
template <typename Key>
[[nodiscard]] constexpr unsigned segment_count(const Key* keys, unsigned count, interp mode) noexcept {
    unsigned n = 0;
    for (unsigned i = 0; i + 1 < count; ++i) {
        n += keys[i].mode == mode ? 1u : 0u;
    }
    return n;
}

/// Fills each key's derived data (t_next, slope, the Bézier segment). Call once after the keys
/// are final; sampling assumes it. `shapes` is parallel to `keys`. The Bézier segments take the
/// `table_count` inverse tables at `tables` in order, while they last (floating point; the rest
/// solve each sample the careful way, to the same tolerance); returns how many were used. The
/// tables must outlive the shapes.
template <typename V>
unsigned prepare_scalar_keys(scalar_key<V>* keys, scalar_shape<V>* shapes, unsigned count,
                             bezier_inverse_table<unit_t<V>>* tables = nullptr, unsigned table_count = 0) noexcept {
    unsigned tables_used = 0;
    if (count > 0) {
        keys[count - 1].fast_span = fast_span_end;
        keys[count - 1].slope = V{};
        keys[count - 1].slope_shift = 0;
    }
    for (unsigned i = 0; i + 1 < count; ++i) {
        scalar_key<V>& k = keys[i];
        const scalar_key<V>& next = keys[i + 1];
        // Below INT64_MAX (the exact path's spans).
        const micros span = next.t - k.t < INT64_MAX ? next.t - k.t : INT64_MAX - 1;
        k.fast_span = 0;
        k.slope = V{};
        k.slope_shift = 0;
        k.fit = {};
        if (k.mode == interp::linear) {
            k.fast_span = fast_span_of(span);
            if constexpr (is_fixed_v<V>) {
                const detail::fixed_slope line =
                    detail::fixed_line_slope(detail::wide_difference(next.v.raw(), k.v.raw()), span);
                k.slope = V::from_raw(line.slope);
                k.slope_shift = line.shift;
            } else {
                k.slope = static_cast<V>((static_cast<double>(next.v) - static_cast<double>(k.v)) /
                                         static_cast<double>(span));
            }
        }
        if (k.mode == interp::step) {
            k.fast_span = fast_span_of(span); // the fast path holds the key's value: slope 0
        }
        if constexpr (is_fixed_v<V>) {
            if (k.mode == interp::nearest) {
                k.fast_span = fast_span_of(span);
                k.slope_shift = fixed_nearest;
            }
        }
        if (k.mode == interp::bezier) {
            scalar_shape<V>& sh = shapes[i];
            sh.bez = make_bezier_segment(k.t, k.v, sh.out_dt, sh.out_dv, next.t, next.v, shapes[i + 1].in_dt,
                                         shapes[i + 1].in_dv);
            if (bezier_has_tables<V> && tables_used < table_count) {
                attach_bezier_inverse(sh.bez, tables[tables_used++]);
            }
        }
    }
    return tables_used;
}

/// How many of the keys start a segment that fit_scalar_keys may fit (Bézier, ease, Catmull–Rom,
/// monotone).
template <typename V>
[[nodiscard]] constexpr unsigned scalar_fit_candidates(const scalar_key<V>* keys, unsigned count) noexcept {
    return segment_count(keys, count, interp::bezier) + segment_count(keys, count, interp::ease) +
           segment_count(keys, count, interp::catmull_rom) + segment_count(keys, count, interp::monotone);
}

/// Fits the track's Bézier, ease, Catmull–Rom and monotone segments (scalar_fit.hpp) into
/// `pool`, in order, while it lasts; a no-op where V has no fits. Call after prepare_scalar_keys,
/// once the shapes are final (a loader may still adjust the Bézier control points after
/// preparing); the pool must outlive the keys. A segment the fit does not take samples exactly,
/// as before.
template <typename V>
void fit_scalar_keys(scalar_key<V>* keys, const scalar_shape<V>* shapes, unsigned count,
                     scalar_fit_pool<V>& pool) noexcept;

/// Fits each segment of a scalar bezier_n channel (its keys are the control points of one
/// Bézier; each segment between two keys' times is fitted on its own, as fit_scalar_keys fits a
/// segment) into `pool` while it lasts; a no-op where V has no fits. The pool must outlive the
/// keys.
template <typename V>
void fit_bezier_n_keys(scalar_key<V>* keys, unsigned count, scalar_fit_pool<V>& pool) noexcept;

/// A vec3 key (componentwise curves; no Bézier handles). Where V has fits, `fit` points at the
/// first of its segment's three component fits (x, y, z, one after another in a pool), made by
/// fit_vec3_keys; none: the segment samples exactly.
template <typename V>
struct vec3_key {
    micros t = 0;
    vec3<V> v{};
    interp mode = interp::linear;
    ease_spec<unit_t<V>> ease{};
    [[no_unique_address]] scalar_fit_link<V> fit{};
};

/// How many scalar fits fit_vec3_keys may take for these keys: three for each ease, Catmull–Rom
/// and monotone segment.
template <typename V>
[[nodiscard]] constexpr unsigned vec3_fit_candidates(const vec3_key<V>* keys, unsigned count) noexcept {
    return 3 * (segment_count(keys, count, interp::ease) + segment_count(keys, count, interp::catmull_rom) +
                segment_count(keys, count, interp::monotone));
}

/// Fits the track's ease, Catmull–Rom and monotone segments, each component as fit_scalar_keys
/// fits a scalar segment, into `pool` while it lasts (a segment gets its three fits or none); a
/// no-op where V has no fits. The pool must outlive the keys.
template <typename V>
void fit_vec3_keys(vec3_key<V>* keys, unsigned count, scalar_fit_pool<V>& pool) noexcept;

/// A rotation key: unit quaternion in the unit type U. `arc` caches the slerp arc to the next
/// key, `fit` points at the certified fit of a Catmull–Rom segment (quat_fit.hpp; none: the
/// segment samples through the pyramid); prepare_quat_keys() fills both once after loading. A
/// fit is 768 bytes in double, so the fits live apart, only for the segments that have one.
template <typename U>
struct quat_key {
    micros t = 0;
    quat<U> q{};
    interp mode = interp::slerp;
    slerp_arc<U> arc{};
    const quat_fit<U>* fit = nullptr;
};

/// Fills every key's arc (to its successor) and, for a Catmull–Rom segment (and in fixed point a
/// slerp one), its fit — with the neighbours the sampler takes (clip.cpp: a phantom key mirrored
/// beyond an end key) — into the `fit_count` fits at `fits`, in order, while they last; returns
/// how many were used (a segment whose fit does not certify uses none). The fits must outlive
/// the keys. Call once after the keys are final.
template <typename U>
unsigned prepare_quat_keys(quat_key<U>* keys, unsigned count, quat_fit<U>* fits = nullptr,
                           unsigned fit_count = 0) noexcept {
    unsigned fits_used = 0;
    if (count > 0) {
        keys[count - 1].fit = nullptr; // the last key starts no segment (the fast path relies on it)
    }
    for (unsigned i = 0; i + 1 < count; ++i) {
        quat_key<U>& k1 = keys[i];
        const quat_key<U>& k2 = keys[i + 1];
        k1.arc = make_slerp_arc(k1.q, k2.q);
        k1.fit = nullptr;
        if constexpr (is_fixed_v<U>) {
            if (k1.mode == interp::slerp && fits_used < fit_count) {
                fits[fits_used] = make_slerp_fit(k1.q, k2.q, k1.t, k2.t);
                if (fits[fits_used].valid) {
                    k1.fit = &fits[fits_used++];
                }
            }
        }
        if (k1.mode == interp::catmull_rom && fits_used < fit_count) {
            const bool before = i > 0, after = i + 2 < count;
            const quat<U> q0 = before ? keys[i - 1].q : mirror_rotation(k1.q, k2.q);
            const micros t0 = before ? keys[i - 1].t : k1.t - (k2.t - k1.t);
            const quat<U> q3 = after ? keys[i + 2].q : mirror_rotation(k2.q, k1.q);
            const micros t3 = after ? keys[i + 2].t : k2.t + (k2.t - k1.t);
            fits[fits_used] = make_quat_fit(q0, k1.q, k2.q, q3, t0, k1.t, k2.t, t3);
            if (fits[fits_used].valid) {
                k1.fit = &fits[fits_used++];
            }
        }
    }
    return fits_used;
}

} // namespace kr::core
