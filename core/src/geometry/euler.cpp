// Euler extraction, derived for R = R_i(a) R_j(b) R_k(c) with active rotations.
//
// Tait–Bryan (i, j, k all different; s = +1 when (i, j, k) is a cyclic permutation of XYZ):
//   column k of R = R_i(a) R_j(b) e_k = [i: s·sin b,  j: −s·sin a·cos b,  k: cos a·cos b]
//   row i of R    = e_iᵀ R_j(b) R_k(c) = [i: cos b·cos c,  j: −s·cos b·sin c,  k: s·sin b]
// Proper (i, j, i; k the remaining axis, s the parity of (i, j, k)):
//   column i of R = [i: cos b,  j: sin a·sin b,  k: −s·cos a·sin b]
// In both cases the third angle is solved from M = R_i(a)ᵀ R, whose row j is
//   M[j][n] = cos a·R[j][n] + s·sin a·R[k][n],
// so the triple rebuilds R for whatever a was chosen (this is what makes near-lock safe).
#include "kr/core/geometry/euler.hpp"

#include "kr/core/assert.hpp"
#include "kr/core/geometry/instantiate.hpp"
#include "kr/core/geometry/rotation_matrix.hpp"

namespace kr::core {
namespace {

struct order_info {
    euler_axes axes;
    const char* name;
};

constexpr order_info orders[euler_order_count] = {
    {{0, 1, 2}, "XYZ"}, {{0, 2, 1}, "XZY"}, {{1, 0, 2}, "YXZ"}, {{1, 2, 0}, "YZX"},
    {{2, 0, 1}, "ZXY"}, {{2, 1, 0}, "ZYX"}, {{0, 1, 0}, "XYX"}, {{0, 2, 0}, "XZX"},
    {{1, 0, 1}, "YXY"}, {{1, 2, 1}, "YZY"}, {{2, 0, 2}, "ZXZ"}, {{2, 1, 2}, "ZYZ"},
};

const order_info& info(euler_order order) {
    const auto index = static_cast<unsigned>(order);
    KR_ASSERT(index < static_cast<unsigned>(euler_order_count));
    return orders[index];
}

template <typename T>
quat<T> about_axis(int axis, T angle) {
    const T half = angle * from_double<T>(0.5);
    const T s = sin(half);
    quat<T> q{cos(half), T(0), T(0), T(0)};
    (axis == 0 ? q.x : axis == 1 ? q.y : q.z) = s;
    return q;
}

template <typename T>
constexpr T signed_by(int sign, T v) {
    return sign > 0 ? v : -v;
}

} // namespace

euler_axes axes_of(euler_order order) noexcept { return info(order).axes; }

const char* name_of(euler_order order) noexcept { return info(order).name; }

bool parse_euler_order(const char* text, euler_order& out) noexcept {
    if (text == nullptr) {
        return false;
    }
    char upper[4] = {};
    for (int n = 0; n < 4; ++n) {
        char c = text[n];
        if (n == 3) {
            if (c != '\0') {
                return false;
            }
            break;
        }
        if (c >= 'a' && c <= 'z') {
            c = static_cast<char>(c - 'a' + 'A');
        }
        if (c != 'X' && c != 'Y' && c != 'Z') {
            return false;
        }
        upper[n] = c;
    }
    for (int i = 0; i < euler_order_count; ++i) {
        const char* name = orders[i].name;
        if (name[0] == upper[0] && name[1] == upper[1] && name[2] == upper[2]) {
            out = static_cast<euler_order>(i);
            return true;
        }
    }
    return false;
}

template <typename T>
quat<T> from_euler(euler_order order, vec3<T> angles) noexcept {
    const euler_axes ax = axes_of(order);
    return about_axis(ax.first, angles.x) * about_axis(ax.second, angles.y) * about_axis(ax.third, angles.z);
}

template <typename T>
euler_leading<T> leading_euler_angles(const mat3<T>& r, euler_order order) noexcept {
    const euler_axes ax = axes_of(order);
    const int i = ax.first;
    const int j = ax.second;
    const int k = 3 - i - j; // the axis not among the first two
    const int s = (j == (i + 1) % 3) ? 1 : -1;
    const auto& m = r.m;
    const T threshold = scalar_traits<T>::gimbal_threshold();

    T a;
    T b;
    if (!is_proper(order)) {
        const T cos_b = hypot(m[i][i], m[i][j]);
        b = atan2(signed_by(s, m[i][k]), cos_b);
        a = cos_b > threshold ? atan2(signed_by(-s, m[j][k]), m[k][k])
                              : atan2(signed_by(s, m[k][j]), m[j][j]); // lock: put all into a
    } else {
        const T sin_b = hypot(m[j][i], m[k][i]);
        b = atan2(sin_b, m[i][i]);
        a = sin_b > threshold ? atan2(m[j][i], signed_by(-s, m[k][i]))
                              : atan2(signed_by(s, m[k][j]), m[j][j]); // lock: put all into a
    }
    return {a, b};
}

template <typename T>
vec3<T> to_euler(const mat3<T>& r, euler_order order) noexcept {
    const euler_axes ax = axes_of(order);
    const int i = ax.first;
    const int j = ax.second;
    const int k = 3 - i - j;
    const int s = (j == (i + 1) % 3) ? 1 : -1;
    const auto& m = r.m;
    const euler_leading<T> ab = leading_euler_angles(r, order);
    const T a = ab.a1;
    const T b = ab.a2;
    const T ca = cos(a);
    const T sa = sin(a);
    // Row j of M = R_i(a)ᵀ R gives c (see the derivation at the top of the file).
    const T mjj = ca * m[j][j] + signed_by(s, sa * m[k][j]);
    T c;
    if (!is_proper(order)) {
        const T mji = ca * m[j][i] + signed_by(s, sa * m[k][i]);
        c = atan2(signed_by(s, mji), mjj);
    } else {
        const T mjk = ca * m[j][k] + signed_by(s, sa * m[k][k]);
        c = atan2(signed_by(-s, mjk), mjj);
    }
    return {a, b, c};
}

template <typename T>
vec3<T> to_euler(quat<T> q, euler_order order) noexcept {
    return to_euler(to_matrix(q), order);
}

#define KR_INSTANTIATE(T)                                                                                              \
    template quat<T> from_euler(euler_order, vec3<T>) noexcept;                                                        \
    template vec3<T> to_euler(const mat3<T>&, euler_order) noexcept;                                                   \
    template euler_leading<T> leading_euler_angles(const mat3<T>&, euler_order) noexcept;                              \
    template vec3<T> to_euler(quat<T>, euler_order) noexcept;
KR_FOR_EACH_GEOMETRY_SCALAR(KR_INSTANTIATE)
#undef KR_INSTANTIATE

} // namespace kr::core
