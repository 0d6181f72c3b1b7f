// Keyframes as tracks store them: plain structs in caller-owned arrays (a loader's vectors on a
// PC, constant arrays in flash on a microcontroller). A key's `mode` and its per-mode data
// describe the segment that STARTS at that key; the last key's mode is unused.
#pragma once

#include "kr/core/curves/easing.hpp"
#include "kr/core/curves/interp.hpp"
#include "kr/core/curves/slerp.hpp"
#include "kr/core/geometry/quat.hpp"
#include "kr/core/number/numeric.hpp"

namespace kr::core {

/// A scalar key. Bézier handles are relative to the key: in_dt ≤ 0 ≤ out_dt (µs), dv in values.
template <typename V>
struct scalar_key {
    micros t = 0;
    V v{};
    interp mode = interp::linear;
    micros in_dt = 0;
    V in_dv{};
    micros out_dt = 0;
    V out_dv{};
    ease_spec<unit_t<V>> ease{};
};

/// A vec3 key (componentwise curves; no Bézier handles).
template <typename V>
struct vec3_key {
    micros t = 0;
    vec3<V> v{};
    interp mode = interp::linear;
    ease_spec<unit_t<V>> ease{};
};

/// A rotation key: unit quaternion in the unit type U. `arc` caches the slerp arc to the next
/// key; prepare_quat_keys() fills it once after loading.
template <typename U>
struct quat_key {
    micros t = 0;
    quat<U> q{};
    interp mode = interp::slerp;
    slerp_arc<U> arc{};
};

/// Fills every key's arc (to its successor). Call once after the keys are final.
template <typename U>
void prepare_quat_keys(quat_key<U>* keys, unsigned count) noexcept {
    for (unsigned i = 0; i + 1 < count; ++i) {
        keys[i].arc = make_slerp_arc(keys[i].q, keys[i + 1].q);
    }
}

} // namespace kr::core
