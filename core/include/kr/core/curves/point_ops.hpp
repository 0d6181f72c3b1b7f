// lerp and lerp_time for vec3 points, componentwise, so curve templates written for a point
// type P work for scalars (number/numeric.hpp) and vec3 alike.
#pragma once

#include "kr/core/geometry/vec3.hpp"
#include "kr/core/number/numeric.hpp"

namespace kr::core {

template <typename V>
[[nodiscard]] constexpr vec3<V> lerp_time(vec3<V> a, vec3<V> b, micros num, micros den) noexcept {
    return {lerp_time(a.x, b.x, num, den), lerp_time(a.y, b.y, num, den), lerp_time(a.z, b.z, num, den)};
}

template <typename V>
[[nodiscard]] constexpr vec3<V> lerp(vec3<V> a, vec3<V> b, unit_t<V> s) noexcept {
    return {lerp(a.x, b.x, s), lerp(a.y, b.y, s), lerp(a.z, b.z, s)};
}

template <typename V>
[[nodiscard]] constexpr vec3<V> lerp_scaled(vec3<V> a, vec3<V> b, unit_t<V> s, int log2) noexcept {
    return {lerp_scaled(a.x, b.x, s, log2), lerp_scaled(a.y, b.y, s, log2), lerp_scaled(a.z, b.z, s, log2)};
}

} // namespace kr::core
