#include "kr/core/tracks/clip.hpp"

#include <type_traits>

#include "kr/core/assert.hpp"
#include "kr/core/curves/bezier.hpp"
#include "kr/core/curves/catmull_rom.hpp"
#include "kr/core/curves/monotone.hpp"

namespace kr::core {
namespace {

// The Catmull–Rom neighbours of segment i, with phantom keys mirrored at the ends.
template <typename P, typename Keys, typename ValueOf, typename Mirror>
P catmull_rom_segment(const Keys& keys, std::uint32_t i, micros t, ValueOf value_of, Mirror mirror) {
    const std::uint32_t n = static_cast<std::uint32_t>(keys.size());
    const auto& k1 = keys[i];
    const auto& k2 = keys[i + 1];
    const P p1 = value_of(k1);
    const P p2 = value_of(k2);
    const bool has_before = i > 0;
    const bool has_after = i + 2 < n;
    const P p0 = has_before ? value_of(keys[i - 1]) : mirror(p1, p2);
    const micros t0 = has_before ? keys[i - 1].t : k1.t - (k2.t - k1.t);
    const P p3 = has_after ? value_of(keys[i + 2]) : mirror(p2, p1);
    const micros t3 = has_after ? keys[i + 2].t : k2.t + (k2.t - k1.t);
    if constexpr (requires { p1.w; }) {
        return quat_catmull_rom(p0, p1, p2, p3, t0, k1.t, k2.t, t3, t);
    } else {
        return catmull_rom_time(p0, p1, p2, p3, t0, k1.t, k2.t, t3, t);
    }
}

// The monotone cubic of segment i (no phantom keys: the ends have their own rule).
template <typename P, typename Keys>
P monotone_segment(const Keys& keys, std::uint32_t i, micros t) {
    const std::uint32_t n = static_cast<std::uint32_t>(keys.size());
    const bool has_before = i > 0, has_after = i + 2 < n;
    const auto& k1 = keys[i];
    const auto& k2 = keys[i + 1];
    const P p0 = has_before ? keys[i - 1].v : k1.v;
    const P p3 = has_after ? keys[i + 2].v : k2.v;
    const micros t0 = has_before ? keys[i - 1].t : k1.t - 1, t3 = has_after ? keys[i + 2].t : k2.t + 1;
    auto one = [&](auto a0, auto a1, auto a2, auto a3) {
        return monotone_cubic(a0, a1, a2, a3, t0, k1.t, k2.t, t3, has_before, has_after, t);
    };
    if constexpr (requires { k1.v.x; }) {
        return P{one(p0.x, k1.v.x, k2.v.x, p3.x), one(p0.y, k1.v.y, k2.v.y, p3.y), one(p0.z, k1.v.z, k2.v.z, p3.z)};
    } else {
        return one(p0, k1.v, k2.v, p3);
    }
}

// Scalar and vec3 tracks share everything but Bézier handles (scalar only) and the prepared
// 1/span fast path: P is the point type (V or vec3<V>), Key its key type.
// A value as the unit type (Q16.16 → Q3.29 in fixed point; the same type in floating point).
template <typename U, typename V>
U to_unit(V v) {
    if constexpr (is_fixed_v<V>) {
        return U::convert(v);
    } else {
        return static_cast<U>(v);
    }
}

// v + dv·elapsed/dt in raw fixed point, dv wide (a change between two keys can need 33 bits):
// rounded and saturated, without a 64-bit division (Cortex-M0): both times are brought into 31
// bits together (the ratio kept), then one 64/32 division.
inline std::int32_t along_raw(std::int32_t v, std::int64_t dv, micros dt, micros elapsed) {
    const bool negative = (elapsed < 0) != (dt < 0);
    micros e = elapsed < 0 ? -elapsed : elapsed, d = dt < 0 ? -dt : dt;
    while (e > INT32_MAX || d > INT32_MAX) {
        e >>= 1;
        d >>= 1;
    }
    if (d == 0) { // a ratio beyond 2^31: as far as the number type goes
        const bool up = (dv > 0) != negative;
        return dv == 0 ? v : (up ? INT32_MAX : INT32_MIN);
    }
    const std::int64_t step = detail::muldiv_round_wide(dv, e, d);
    return detail::add_wide(v, negative ? -step : step);
}

// The straight line through a key along (dt, dv) — v + dv·elapsed/dt — for linear
// extrapolation; `to` − `from` is dv when the direction is a segment between two keys.
template <typename V>
V along(V v, V dv, micros dt, micros elapsed) {
    if (dt == 0) {
        return v; // no direction: hold
    }
    if constexpr (is_fixed_v<V>) {
        return V::from_raw(along_raw(v.raw(), dv.raw(), dt, elapsed));
    } else {
        return v + dv * static_cast<V>(static_cast<double>(elapsed) / static_cast<double>(dt));
    }
}

// The line through key `k` and key `other`, `elapsed` from k: linear extrapolation of an end
// segment, its change taken from the keys themselves (it can be twice the value range).
template <typename V, typename Key>
V along_segment(const Key& k, const Key& other, micros elapsed) {
    if constexpr (is_fixed_v<V>) {
        return V::from_raw(
            along_raw(k.v.raw(), detail::wide_difference(other.v.raw(), k.v.raw()), other.t - k.t, elapsed));
    } else {
        return along(k.v, other.v - k.v, other.t - k.t, elapsed);
    }
}

// A fitted Bézier segment's value `elapsed` µs in (0 < elapsed < span), where its cell has no
// certified piece — the same on the fast path and the general one. The time ratio is the fit's
// own (one prepared multiply, within 2⁻³⁰ of the span below the exact one), not a division.
template <typename V>
V exact_fitted_bezier(const scalar_fit<V>& fit, const bezier_segment<V>& bez, std::uint32_t elapsed) {
    const std::uint32_t x = scalar_fit_ratio(fit, elapsed); // Q31, < 2³¹
    return sample_bezier(bez, unit_t<V>::from_raw(static_cast<std::int32_t>((x + 2) >> 2)));
}

template <typename V, typename P, typename Key, typename Shape>
P sample_point_track(std::span<const Key> keys, const Shape* shapes, interp channel_mode, micros t,
                     track_cursor& cursor, extrapolation extend = extrapolation::constant) {
    const auto n = static_cast<std::uint32_t>(keys.size());
    if (n == 0) {
        return P{};
    }
    if (channel_mode == interp::bezier_n) {
        if (t <= keys[0].t) {
            return keys[0].v;
        }
        if (t >= keys[n - 1].t) {
            return keys[n - 1].v;
        }
        if constexpr (std::is_same_v<P, V> && scalar_fit_traits<V>::enabled) {
            // A fitted segment (fit_bezier_n_keys) where its piece is certified.
            const std::uint32_t i = find_segment(n, t, cursor, [&](std::uint32_t j) { return keys[j].t; });
            const Key& k = keys[i];
            std::int32_t fitted = 0;
            if (k.fit.fit != nullptr && t > k.t && i + 1 < n &&
                sample_scalar_fit(*k.fit.fit, k.v.raw(), static_cast<std::uint32_t>(t - k.t), fitted)) {
                return V::from_raw(fitted);
            }
        }
        const unit_t<V> s = time_ratio<V>(t - keys[0].t, keys[n - 1].t - keys[0].t);
        return de_casteljau<P>(static_cast<int>(n), s, [&](int i) { return keys[static_cast<std::uint32_t>(i)].v; });
    }
    const std::uint32_t i = find_segment(n, t, cursor, [&](std::uint32_t j) { return keys[j].t; });
    const Key& k = keys[i];
    constexpr bool is_scalar = std::is_same_v<P, V>;
    if (t <= k.t || i + 1 == n) {
        if constexpr (is_scalar) {
            if (extend == extrapolation::linear && t != k.t) {
                // A linear end key continues its segment's line, taken from the two keys (their
                // change can be twice the value range, which no handle holds); other end keys
                // follow their handle, which the loader prepared (step and nearest: flat).
                const bool before = t < k.t;
                if (k.mode == interp::linear && n > 1) {
                    return along_segment<V>(k, before ? keys[1] : keys[n - 2], t - k.t);
                }
                return before ? along(k.v, shapes[0].in_dv, shapes[0].in_dt, t - k.t)
                              : along(k.v, shapes[n - 1].out_dv, shapes[n - 1].out_dt, t - k.t);
            }
        }
        return k.v; // before the first key, exactly at a key, or after the last
    }
    const Key& k1 = keys[i + 1];
    const micros elapsed = t - k.t;
    if constexpr (is_scalar) {
        // The common case first: a multiply by the prepared slope instead of a division.
        if (k.mode == interp::linear) {
            if constexpr (is_fixed_v<V>) {
                if (k.slope_shift != fixed_line_unprepared) {
                    return V::from_raw(detail::fixed_line_at(k.v.raw(), k.slope.raw(), k.slope_shift,
                                                             static_cast<std::uint32_t>(elapsed))); // < span < 2^31
                }
            } else {
                return k.v + static_cast<V>(elapsed) * k.slope;
            }
        }
    }
    if constexpr (is_scalar && scalar_fit_traits<V>::enabled) {
        // A fitted segment (Bézier, ease, Catmull–Rom), where its piece is certified: what the
        // fast path computes, bit for bit.
        std::int32_t fitted = 0;
        if (k.slope_shift == fixed_fitted) {
            if (sample_scalar_fit(*k.fit.fit, k.v.raw(), static_cast<std::uint32_t>(elapsed), fitted)) {
                return V::from_raw(fitted);
            }
            if (k.mode == interp::bezier) {
                return exact_fitted_bezier(*k.fit.fit, shapes[i].bez, static_cast<std::uint32_t>(elapsed));
            }
        }
    }
    if constexpr (!is_scalar && scalar_fit_traits<V>::enabled) {
        // A fitted vec3 segment: its three components share the time ratio (one span).
        if (k.fit.fit != nullptr) {
            const scalar_fit<V>* f = k.fit.fit;
            const std::uint32_t x = scalar_fit_ratio(f[0], static_cast<std::uint32_t>(elapsed));
            std::int32_t a = 0, b = 0, c = 0;
            if (sample_scalar_fit_at(f[0], k.v.x.raw(), x, a) && sample_scalar_fit_at(f[1], k.v.y.raw(), x, b) &&
                sample_scalar_fit_at(f[2], k.v.z.raw(), x, c)) {
                return P{V::from_raw(a), V::from_raw(b), V::from_raw(c)};
            }
        }
    }
    const micros span = k1.t - k.t;
    switch (k.mode) {
    case interp::step: return k.v;
    case interp::nearest: return 2 * elapsed >= span ? k1.v : k.v;
    case interp::bezier:
        if constexpr (is_scalar) {
            return sample_bezier(shapes[i].bez, time_ratio<V>(elapsed, span));
        } else {
            return lerp_time(k.v, k1.v, elapsed, span); // not valid for vec3; loaders reject it
        }
    case interp::ease:
        if constexpr (is_scalar) {
            return ease_between(k.v, k1.v, shapes[i].ease, elapsed, span, k1.v < k.v);
        } else {
            return lerp_scaled(k.v, k1.v, ease_progress<V>(k.ease, elapsed, span), k.ease.scale_log2);
        }
    case interp::catmull_rom:
        return catmull_rom_segment<P>(
            keys, i, t, [](const Key& key) { return key.v; }, [](P a, P b) { return mirror_point(a, b); });
    case interp::monotone: return monotone_segment<P>(keys, i, t);
    default: return lerp_time(k.v, k1.v, elapsed, span);
    }
}

} // namespace

template <typename V>
V sample_scalar_track(std::span<const scalar_key<V>> keys, std::span<const scalar_shape<V>> shapes, interp channel_mode,
                      micros t, track_cursor& cursor, extrapolation extend) noexcept {
    KR_ASSERT(shapes.size() >= keys.size());
    return sample_point_track<V, V>(keys, shapes.data(), channel_mode, t, cursor, extend);
}

template <typename V>
vec3<V> sample_vec3_track(std::span<const vec3_key<V>> keys, interp channel_mode, micros t,
                          track_cursor& cursor) noexcept {
    return sample_point_track<V, vec3<V>>(keys, static_cast<const void*>(nullptr), channel_mode, t, cursor);
}

template <typename U>
quat<U> sample_quat_track(std::span<const quat_key<U>> keys, micros t, track_cursor& cursor) noexcept {
    const auto n = static_cast<std::uint32_t>(keys.size());
    if (n == 0) {
        return quat<U>::identity();
    }
    const std::uint32_t i = find_segment(n, t, cursor, [&](std::uint32_t j) { return keys[j].t; });
    const quat_key<U>& k = keys[i];
    if (t <= k.t || i + 1 == n) {
        return k.q;
    }
    const quat_key<U>& k1 = keys[i + 1];
    const micros span = k1.t - k.t;
    const micros elapsed = t - k.t;
    switch (k.mode) {
    case interp::step: return k.q;
    case interp::nearest: return 2 * elapsed >= span ? k1.q : k.q;
    case interp::nlerp: return nlerp(k.q, k1.q, unit_ratio<U>(elapsed, span));
    case interp::catmull_rom:
        if (k.fit != nullptr) {
            return sample_quat_fit(*k.fit, elapsed, span);
        }
        return catmull_rom_segment<quat<U>>(
            keys, i, t, [](const quat_key<U>& key) { return key.q; },
            [](quat<U> a, quat<U> b) { return mirror_rotation(a, b); });
    default:
        if (k.fit != nullptr) { // fixed point: a fitted slerp segment
            return sample_quat_fit(*k.fit, elapsed, span);
        }
        return slerp(k.q, k1.q, k.arc, unit_ratio<U>(elapsed, span));
    }
}

namespace {

// fast_offset in [vec3_licence, quat_licence): a fitted vec3 segment, whose key's index in the
// clip's vec3 keys is the rest; in [quat_licence, no_fast_path): a fitted rotation segment (slerp
// or Catmull–Rom), likewise in the quat keys (fixed point only).
inline constexpr std::uint32_t vec3_licence = 0x80000000u;
inline constexpr std::uint32_t quat_licence = 0xC0000000u;

// The keys whose byte offsets fit a cursor's lower 31 bits (beyond, tracks take the general
// path): the upper half of fast_offset's values licenses fitted vec3 segments instead.
template <typename V>
inline constexpr std::uint64_t fast_path_key_limit = (vec3_licence - 1) / sizeof(scalar_key<V>);

// A key time the fast path can take: with 32-bit fast times, in [0, fast_time_window) (the
// keys of a track between its first and its last then are too).
constexpr bool in_fast_window(micros t) noexcept { return !fast_time_is_narrow || (t >= 0 && t < fast_time_window); }

// The sample time as the fast path compares it: with 32-bit fast times, clamped into the window.
// A licensed track's keys all lie inside it, and it holds its end values, so its value at a time
// before the window is its value at 0, and after the window its value at the window's last µs.
constexpr fast_time fast_now(micros t) noexcept {
    if constexpr (fast_time_is_narrow) {
        return static_cast<fast_time>(t < 0 ? 0 : (t < fast_time_window ? t : fast_time_window - 1));
    } else {
        return static_cast<fast_time>(t);
    }
}

// One channel of any type and mode: sample_clip's general path.
template <typename V>
void sample_channel(const clip_view<V>& clip, std::size_t c, micros t, track_cursor& cursor,
                    channel_sample<V>* sample) noexcept {
    const track_desc& d = clip.tracks[c];
    switch (d.type) {
    case channel_type::scalar:
        sample[c].scalar = sample_scalar_track(clip.scalar_keys.subspan(d.first_key, d.key_count),
                                               clip.scalar_shapes.subspan(d.first_key, d.key_count), d.channel_mode, t,
                                               cursor, d.extend);
        // The licence for the fast path: a track whose segments all start at a key (not
        // bezier_n), that holds its end values, whose keys were prepared as one range (its
        // last key marks the end, so the fast path never steps past it) and lie in the window
        // of fast times (keys.hpp). Whether the current segment has a fast span, its key says.
        cursor.fast_offset = d.key_count > 0 && d.channel_mode != interp::bezier_n &&
                                     d.extend == extrapolation::constant && cursor.segment < d.key_count &&
                                     clip.scalar_keys[d.first_key + d.key_count - 1].fast_span == fast_span_end &&
                                     in_fast_window(clip.scalar_keys[d.first_key].t) &&
                                     in_fast_window(clip.scalar_keys[d.first_key + d.key_count - 1].t) &&
                                     std::uint64_t{d.first_key} + d.key_count <= fast_path_key_limit<V>
                                 ? static_cast<std::uint32_t>((d.first_key + cursor.segment) * sizeof(scalar_key<V>))
                                 : track_cursor::no_fast_path;
        break;
    case channel_type::vec3:
        sample[c].vec = sample_vec3_track(clip.vec3_keys.subspan(d.first_key, d.key_count), d.channel_mode, t, cursor);
        // A fitted segment (not the last key's, not bezier_n) of a track in the window of fast
        // times (keys.hpp) licenses the fast path for its key.
        cursor.fast_offset = track_cursor::no_fast_path;
        if constexpr (scalar_fit_traits<V>::enabled) {
            const std::uint64_t key = std::uint64_t{d.first_key} + cursor.segment;
            if (d.channel_mode != interp::bezier_n && cursor.segment + 1 < d.key_count &&
                key < quat_licence - vec3_licence && clip.vec3_keys[static_cast<std::size_t>(key)].fit.fit != nullptr &&
                in_fast_window(clip.vec3_keys[d.first_key].t) &&
                in_fast_window(clip.vec3_keys[d.first_key + d.key_count - 1].t)) {
                cursor.fast_offset = vec3_licence + static_cast<std::uint32_t>(key);
            }
        }
        break;
    case channel_type::quat:
        if (d.channel_mode == interp::components) {
            // Four scalar tracks sampled earlier in this loop (first_key is the w track's
            // index): each component on its own curve, then normalised — Blender's way.
            using U = unit_t<V>;
            const channel_sample<V>* w = sample + d.first_key;
            sample[c].rot = normalized(quat<U>{to_unit<U>(w[0].scalar), to_unit<U>(w[1].scalar),
                                               to_unit<U>(w[2].scalar), to_unit<U>(w[3].scalar)});
            break;
        }
        sample[c].rot = sample_quat_track(clip.quat_keys.subspan(d.first_key, d.key_count), t, cursor);
        // A fitted segment (not the last key's) of a track in the window of fast times, whose
        // keys were prepared as one range (its last key has no fit, so a key with a fit is never
        // the track's last: the fast path may step on to it), licenses the fast path for its key.
        cursor.fast_offset = track_cursor::no_fast_path;
        if constexpr (scalar_fit_traits<V>::enabled) {
            const std::uint64_t key = std::uint64_t{d.first_key} + cursor.segment;
            if (cursor.segment + 1 < d.key_count && key < track_cursor::no_fast_path - quat_licence &&
                clip.quat_keys[static_cast<std::size_t>(key)].fit != nullptr &&
                clip.quat_keys[d.first_key + d.key_count - 1].fit == nullptr && // prepared as one range
                in_fast_window(clip.quat_keys[d.first_key].t) &&
                in_fast_window(clip.quat_keys[d.first_key + d.key_count - 1].t)) {
                cursor.fast_offset = quat_licence + static_cast<std::uint32_t>(key);
            }
        }
        break;
    }
}

// What the general path needs besides the cursor: in one struct on the stack, so the fast loop
// below holds only its own values in registers across the call — which is out of line for the
// same reason.
template <typename V>
struct general_path {
    const clip_view<V>* clip;
    track_cursor* cursors;
    channel_sample<V>* samples;
    micros t;
};

template <typename V>
[[gnu::noinline]] void sample_channel_at(const general_path<V>& g, track_cursor* cursor) noexcept {
    sample_channel(*g.clip, static_cast<std::size_t>(cursor - g.cursors), g.t, *cursor, g.samples);
}

// A fixed-point key's fast path with a marker (keys.hpp) other than nearest: a fitted segment,
// or a line too long to prepare. An ease's cell without a certified piece is eased exactly here,
// as the general path would (the key's shape is in the clip's array parallel to its keys): for
// eases with kinks (bounce) such cells are a fifth of the segment, and the general path's
// dispatch would cost more than the ease itself. False: the general path samples it (another
// mode's cell without a certified piece).
template <typename V>
[[gnu::noinline]] bool marked_from_key(const scalar_key<V>* k, fast_time elapsed, const clip_view<V>& clip, V& out) {
    switch (k->slope_shift) {
    case fixed_fitted: {
        if (elapsed == 0) {
            out = k->v; // exactly the key's value at its time
            return true;
        }
        std::int32_t raw = 0;
        if (sample_scalar_fit(*k->fit.fit, k->v.raw(), static_cast<std::uint32_t>(elapsed), raw)) {
            out = V::from_raw(raw);
            return true;
        }
        // A key with a fit is never its track's last: k[1] is the segment's end.
        const scalar_shape<V>& shape = clip.scalar_shapes[static_cast<std::size_t>(k - clip.scalar_keys.data())];
        if (k->mode == interp::bezier) {
            out = exact_fitted_bezier(*k->fit.fit, shape.bez, static_cast<std::uint32_t>(elapsed));
            return true;
        }
        if (k->mode != interp::ease) {
            return false;
        }
        out = ease_between(k->v, k[1].v, shape.ease, static_cast<micros>(elapsed), k[1].t - k->t, k[1].v < k->v);
        return true;
    }
    default: // a line too long to prepare (never the last key, which holds with slope 0)
        out = lerp_time(k->v, k[1].v, static_cast<micros>(elapsed), k[1].t - k->t);
        return true;
    }
}

// The value elapsed µs into the fast span of key k (t ≥ k.t, elapsed < k.fast_span) — what
// the general path computes there, bit for bit: v + elapsed·slope (a step's slope is 0) in
// floating point; in fixed point the prepared line, or what the key's marker says. False: take
// the general path.
template <typename V>
[[gnu::always_inline]] inline bool fast_from_key(const scalar_key<V>* k, fast_time elapsed, const clip_view<V>& clip,
                                                 V& out) {
    if constexpr (is_fixed_v<V>) {
        if (k->slope_shift < fixed_marker_first) [[likely]] {
            // A prepared line's span is below 2^31 µs (keys.hpp), and so is elapsed.
            out = V::from_raw(
                detail::fixed_line_at(k->v.raw(), k->slope.raw(), k->slope_shift, static_cast<std::uint32_t>(elapsed)));
            return true;
        }
        if (k->slope_shift == fixed_nearest) { // the key's value, then the next key's from half the span
            out = 2 * elapsed >= k->fast_span ? k[1].v : k->v; // elapsed < span < 2^31: no overflow
            return true;
        }
        return marked_from_key(k, elapsed, clip, out);
    } else {
        (void)clip;
        out = k->v + static_cast<V>(elapsed) * k->slope;
        return true;
    }
}

} // namespace

// A licensed vec3 key's fitted segment at `now`, if t is inside it and all three pieces are
// certified; false: the general path. Out of line, so the scalar loop keeps its registers.
template <typename V>
[[gnu::noinline]] bool fitted_vec3_fast(const vec3_key<V>* k, fast_time now, vec3<V>& out) noexcept {
    // Both keys lie in the window of fast times (the licence), so their difference is exact.
    const fast_time elapsed = now - static_cast<fast_time>(k->t);
    if (elapsed >= static_cast<fast_time>(k[1].t) - static_cast<fast_time>(k->t)) {
        return false;
    }
    if (elapsed == 0) {
        out = k->v; // the key's own value at its time
        return true;
    }
    const scalar_fit<V>* f = k->fit.fit;
    const std::uint32_t x = scalar_fit_ratio(f[0], static_cast<std::uint32_t>(elapsed));
    std::int32_t a = 0, b = 0, c = 0;
    if (sample_scalar_fit_at(f[0], k->v.x.raw(), x, a) && sample_scalar_fit_at(f[1], k->v.y.raw(), x, b) &&
        sample_scalar_fit_at(f[2], k->v.z.raw(), x, c)) {
        out = {V::from_raw(a), V::from_raw(b), V::from_raw(c)};
        return true;
    }
    return false;
}

// The licensed rotation key's fitted segment at `now` — or the next key's, if t has moved on
// into it and it is fitted too (then it is not its track's last key: the licence) — if t is
// inside it; false: the general path. What sample_quat_track computes there, bit for bit (the
// same fit, and the key's own rotation at its time).
template <typename U>
[[gnu::noinline]] bool fitted_quat_fast(const quat_key<U>* keys, track_cursor& cursor, fast_time now,
                                        quat<U>& out) noexcept {
    const quat_key<U>* k = keys + (cursor.fast_offset - quat_licence);
    fast_time elapsed = now - static_cast<fast_time>(k->t);
    fast_time span = static_cast<fast_time>(k[1].t) - static_cast<fast_time>(k->t);
    if (elapsed >= span) {
        if (static_cast<std::make_signed_t<fast_time>>(elapsed) < 0 || k[1].fit == nullptr) {
            return false;
        }
        ++k;
        elapsed = now - static_cast<fast_time>(k->t);
        span = static_cast<fast_time>(k[1].t) - static_cast<fast_time>(k->t);
        if (elapsed >= span) {
            return false;
        }
        ++cursor.fast_offset;
        ++cursor.segment;
    }
    if (elapsed == 0) {
        out = k->q;
    } else if (k->fit->ratio_scale != 0) {
        out = sample_quat_fit_prepared(*k->fit, static_cast<std::uint32_t>(elapsed));
    } else {
        out = sample_quat_fit(*k->fit, static_cast<micros>(elapsed), static_cast<micros>(span));
    }
    return true;
}

template <typename V>
void sample_clip(const clip_view<V>& clip, micros t, std::span<track_cursor> cursors,
                 std::span<channel_sample<V>> out) noexcept {
    KR_ASSERT(cursors.size() >= clip.tracks.size() && out.size() >= clip.tracks.size());
    const general_path<V> general{&clip, cursors.data(), out.data(), t};
    track_cursor* const end = cursors.data() + clip.tracks.size();
    // Forward playback mostly stays inside one linear segment, or has just entered the next: a
    // licensed scalar track (cursor.fast_offset) answers those from its key alone — no track
    // descriptor, no search, no dispatch. The unsigned difference folds "t ≥ key" and "t < key
    // + span" into one comparison.
    const char* const key_bytes = reinterpret_cast<const char*>(clip.scalar_keys.data());
    constexpr std::uint32_t key_size = sizeof(scalar_key<V>);
    const std::uint64_t all_bytes = clip.scalar_keys.size() * std::uint64_t{key_size};
    const auto byte_total = static_cast<std::uint32_t>(all_bytes < vec3_licence ? all_bytes : vec3_licence);
    const fast_time now = fast_now(t);
    channel_sample<V>* sample = out.data();
#pragma GCC unroll 4
    for (track_cursor* cursor = cursors.data(); cursor != end; ++cursor, ++sample) {
        const std::uint32_t offset = cursor->fast_offset;
        if (offset < byte_total) [[likely]] {
            const auto* k = reinterpret_cast<const scalar_key<V>*>(key_bytes + offset);
            fast_time elapsed = now - static_cast<fast_time>(k->t);
            // One sample of the key's span below, however the key was found: a single copy of
            // the fast sample keeps the loop small (a Cortex-M0 inlines it only once).
            if (elapsed >= k->fast_span) [[unlikely]] {
                // Not its track's last key (fast_span_end), so the next key belongs to the same
                // track: use it if t is in its fast span. (t before this key cannot be in the
                // next one's; the first test only saves looking.)
                bool found = false;
                if (static_cast<std::make_signed_t<fast_time>>(elapsed) >= 0 && k->fast_span != fast_span_end &&
                    byte_total - offset > key_size) {
                    ++k;
                    elapsed = now - static_cast<fast_time>(k->t);
                    if (elapsed < k->fast_span) {
                        cursor->fast_offset = offset + key_size;
                        ++cursor->segment;
                        found = true;
                    }
                }
#if !(defined(KR_CORE_COMPACT) && KR_CORE_COMPACT)
                // A seek (t left the segment by more than one): found among the track's own
                // keys here, with the licence kept, rather than through the general path's
                // dispatch (half the time of a random seek on a PC; not on small
                // microcontrollers, where the larger loop costs every forward sample a few
                // instructions and seeks are rare).
                if (!found) {
                    const track_desc& d = clip.tracks[static_cast<std::size_t>(cursor - cursors.data())];
                    const scalar_key<V>* keys = clip.scalar_keys.data() + d.first_key;
                    const std::uint32_t i =
                        find_segment(d.key_count, t, *cursor, [&](std::uint32_t j) { return keys[j].t; });
                    k = keys + i;
                    elapsed = now - static_cast<fast_time>(k->t);
                    if (elapsed < k->fast_span) {
                        cursor->fast_offset = static_cast<std::uint32_t>((d.first_key + i) * key_size);
                        found = true;
                    }
                }
#endif
                if (!found) {
                    sample_channel_at(general, cursor);
                    continue;
                }
            }
            if (fast_from_key(k, elapsed, clip, sample->scalar)) [[likely]] {
                continue;
            }
        } else if constexpr (scalar_fit_traits<V>::enabled) {
            // A licensed vec3 segment: its three fits share the time ratio, as the general path
            // samples them (the key's own value at its time, the next key through the general
            // path, which licenses that one). A licensed rotation segment: its fit. One unsigned
            // comparison each for the two ranges of licences.
            const std::uint32_t key = offset - vec3_licence;
            if (key < quat_licence - vec3_licence) {
                if (fitted_vec3_fast(clip.vec3_keys.data() + key, now, sample->vec)) {
                    continue;
                }
            } else if (offset - quat_licence < track_cursor::no_fast_path - quat_licence) {
                if (fitted_quat_fast(clip.quat_keys.data(), *cursor, now, sample->rot)) {
                    continue;
                }
            }
        }
        sample_channel_at(general, cursor);
    }
}

#define KR_INSTANTIATE(V)                                                                                              \
    template V sample_scalar_track(std::span<const scalar_key<V>>, std::span<const scalar_shape<V>>, interp, micros,   \
                                   track_cursor&, extrapolation) noexcept;                                             \
    template vec3<V> sample_vec3_track(std::span<const vec3_key<V>>, interp, micros, track_cursor&) noexcept;          \
    template void sample_clip(const clip_view<V>&, micros, std::span<track_cursor>,                                    \
                              std::span<channel_sample<V>>) noexcept;
KR_INSTANTIATE(float)
KR_INSTANTIATE(double)
KR_INSTANTIATE(q16_16)
#undef KR_INSTANTIATE
template quat<float> sample_quat_track(std::span<const quat_key<float>>, micros, track_cursor&) noexcept;
template quat<double> sample_quat_track(std::span<const quat_key<double>>, micros, track_cursor&) noexcept;
template quat<q3_29> sample_quat_track(std::span<const quat_key<q3_29>>, micros, track_cursor&) noexcept;

} // namespace kr::core
