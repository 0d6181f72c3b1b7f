// 3×3 matrices, row-major: m[row][col]. They act on column vectors: v' = M v.
#pragma once

#include "kr/core/geometry/vec3.hpp"

namespace kr::core {

template <typename T>
struct mat3 {
    T m[3][3]{};

    [[nodiscard]] static constexpr mat3 identity() noexcept {
        mat3 r;
        r.m[0][0] = r.m[1][1] = r.m[2][2] = T(1);
        return r;
    }

    friend constexpr mat3 operator*(const mat3& a, const mat3& b) noexcept {
        mat3 r;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
            }
        }
        return r;
    }

    friend constexpr vec3<T> operator*(const mat3& a, vec3<T> v) noexcept {
        return {a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z,
                a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
                a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z};
    }
};

template <typename T>
[[nodiscard]] constexpr mat3<T> transpose(const mat3<T>& a) noexcept {
    mat3<T> r;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            r.m[i][j] = a.m[j][i];
        }
    }
    return r;
}

template <typename T>
[[nodiscard]] constexpr T determinant(const mat3<T>& a) noexcept {
    return a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
           a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
           a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
}

} // namespace kr::core
