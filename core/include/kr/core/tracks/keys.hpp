// Keyframes as tracks store them: plain structs in caller-owned arrays (a loader's vectors on a
// PC, constant arrays in flash on a microcontroller). A key's `mode` and its per-mode data
// describe the segment that STARTS at that key; the last key's mode is unused.
#pragma once

#include <cstdint>

#include "kr/core/curves/bezier.hpp"
#include "kr/core/curves/easing.hpp"
#include "kr/core/curves/interp.hpp"
#include "kr/core/curves/quat_fit.hpp"
#include "kr/core/curves/slerp.hpp"
#include "kr/core/geometry/quat.hpp"
#include "kr/core/number/numeric.hpp"

namespace kr::core {

/// A scalar key: what every sample reads (40 bytes for double, 32 for float, so forward playback
/// touches few cache lines). How a non-linear segment is shaped lives beside it in a scalar_shape.
template <typename V>
struct scalar_key {
    micros t = 0;
    /// How long after t the value is v + (t − t_key)·slope — the fast path of forward playback,
    /// filled by prepare_scalar_keys: the segment's length for a linear segment, 0 for every
    /// other mode (no fast path), and INT64_MAX for the last key (it holds: slope 0).
    micros linear_span = 0;
    V v{};
    /// (v_next − v)/(t_next − t) per µs for a linear segment, filled by prepare_scalar_keys for
    /// floating point: one key read, no division. Fixed point interpolates exactly per sample
    /// instead (slope stays 0).
    V slope{};
    interp mode = interp::linear;
};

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

/// Fills each key's derived data (t_next, slope, the Bézier segment). Call once after the keys
/// are final; sampling assumes it. `shapes` is parallel to `keys`.
template <typename V>
void prepare_scalar_keys(scalar_key<V>* keys, scalar_shape<V>* shapes, unsigned count) noexcept {
    if (count > 0) {
        keys[count - 1].linear_span = INT64_MAX;
        keys[count - 1].slope = V{};
    }
    for (unsigned i = 0; i + 1 < count; ++i) {
        scalar_key<V>& k = keys[i];
        const scalar_key<V>& next = keys[i + 1];
        // Below INT64_MAX, which marks the last key (the sampler never steps past it).
        const micros span = next.t - k.t < INT64_MAX ? next.t - k.t : INT64_MAX - 1;
        k.linear_span = 0;
        k.slope = V{};
        if (k.mode == interp::linear) {
            k.linear_span = span;
            if constexpr (!is_fixed_v<V>) {
                k.slope = static_cast<V>((static_cast<double>(next.v) - static_cast<double>(k.v)) /
                                         static_cast<double>(span));
            }
        }
        if (k.mode == interp::bezier) {
            scalar_shape<V>& sh = shapes[i];
            sh.bez = make_bezier_segment(k.t, k.v, sh.out_dt, sh.out_dv, next.t, next.v, shapes[i + 1].in_dt,
                                         shapes[i + 1].in_dv);
        }
    }
}

/// A vec3 key (componentwise curves; no Bézier handles).
template <typename V>
struct vec3_key {
    micros t = 0;
    vec3<V> v{};
    interp mode = interp::linear;
    ease_spec<unit_t<V>> ease{};
};

/// A rotation key: unit quaternion in the unit type U. `arc` caches the slerp arc to the next
/// key, `fit` the certified fit of a Catmull–Rom segment (quat_fit.hpp); prepare_quat_keys()
/// fills both once after loading.
template <typename U>
struct quat_key {
    micros t = 0;
    quat<U> q{};
    interp mode = interp::slerp;
    slerp_arc<U> arc{};
    quat_fit<U> fit{};
};

/// Fills every key's arc (to its successor) and, for a Catmull–Rom segment, its fit — with the
/// neighbours the sampler takes (clip.cpp: a phantom key mirrored beyond an end key). Call once
/// after the keys are final.
template <typename U>
void prepare_quat_keys(quat_key<U>* keys, unsigned count) noexcept {
    for (unsigned i = 0; i + 1 < count; ++i) {
        quat_key<U>& k1 = keys[i];
        const quat_key<U>& k2 = keys[i + 1];
        k1.arc = make_slerp_arc(k1.q, k2.q);
        k1.fit = {};
        if (k1.mode == interp::catmull_rom) {
            const bool before = i > 0, after = i + 2 < count;
            const quat<U> q0 = before ? keys[i - 1].q : mirror_rotation(k1.q, k2.q);
            const micros t0 = before ? keys[i - 1].t : k1.t - (k2.t - k1.t);
            const quat<U> q3 = after ? keys[i + 2].q : mirror_rotation(k2.q, k1.q);
            const micros t3 = after ? keys[i + 2].t : k2.t + (k2.t - k1.t);
            k1.fit = make_quat_fit(q0, k1.q, k2.q, q3, t0, k1.t, k2.t, t3);
        }
    }
}

} // namespace kr::core
