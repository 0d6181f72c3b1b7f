// 3-vectors over any core scalar (float, double, fixed<Frac>).
// Right-handed coordinates; angles in radians.
#pragma once

#include "kr/core/number/scalar.hpp"

namespace kr::core {

template <typename T>
struct vec3 {
    T x{};
    T y{};
    T z{};

    friend constexpr vec3 operator+(vec3 a, vec3 b) noexcept { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
    friend constexpr vec3 operator-(vec3 a, vec3 b) noexcept { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
    friend constexpr vec3 operator-(vec3 a) noexcept { return {-a.x, -a.y, -a.z}; }
    friend constexpr vec3 operator*(vec3 a, T s) noexcept { return {a.x * s, a.y * s, a.z * s}; }
    friend constexpr vec3 operator*(T s, vec3 a) noexcept { return a * s; }
    friend constexpr bool operator==(vec3, vec3) noexcept = default;
};

template <typename T>
[[nodiscard]] constexpr T dot(vec3<T> a, vec3<T> b) noexcept {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

template <typename T>
[[nodiscard]] constexpr vec3<T> cross(vec3<T> a, vec3<T> b) noexcept {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

/// Euclidean length (exact sum of squares for fixed point; see hypot).
template <typename T>
[[nodiscard]] T length(vec3<T> a) noexcept {
    return hypot(a.x, a.y, a.z);
}

} // namespace kr::core
