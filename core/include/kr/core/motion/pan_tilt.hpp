// A pan-tilt head as a rotation: R = R_P(pan) · R_T(tilt), the pan axis P fixed to the base
// (usually Z, vertical), the tilt axis T carried by the pan stage (usually Y, sideways), and the
// head looking along the third axis F (X for a Z/Y rig). A show's orientation may also roll the
// head about F, which a pan-tilt cannot do: the decomposition keeps where the head LOOKS — the
// forward vector R·e_F — and drops roll.
//
// With the Euler convention of euler.hpp this is the first two angles of order P,T,F. Tilt is
// in [−π/2, π/2]; pan in (−π, π]; looking straight along ±P (tilt = ±π/2) the aim leaves pan
// undefined, and it is taken from the head's roll there, as leading_euler_angles does.
#pragma once

#include "kr/core/geometry/euler.hpp"
#include "kr/core/geometry/rotation_matrix.hpp"

namespace kr::core {

template <typename T>
struct pan_tilt_angles {
    T pan{};
    T tilt{};
};

/// The Tait–Bryan order "P T F" for pan axis P and tilt axis T (0 = X, 1 = Y, 2 = Z; P ≠ T).
[[nodiscard]] constexpr euler_order pan_tilt_order(int pan_axis, int tilt_axis) noexcept {
    // order index layout of euler_order: xyz, xzy, yxz, yzx, zxy, zyx
    constexpr euler_order table[3][3] = {{euler_order::xyz, euler_order::xyz, euler_order::xzy},
                                         {euler_order::yxz, euler_order::yxz, euler_order::yzx},
                                         {euler_order::zxy, euler_order::zyx, euler_order::zyx}};
    return table[pan_axis][tilt_axis];
}

/// Pan and tilt (radians) that aim the head where q aims it.
///
/// The first two angles of order P,T,F (leading_euler_angles) read only where the head looks,
/// the forward vector f = R·e_F (column F of R): tilt = atan2(±f_P, hypot(f_T, f_F)) and pan =
/// atan2(∓f_T, f_F) (for an orthonormal R, the row hypotenuse leading_euler_angles takes equals
/// the column one). Both are ratios, so f is taken as |q|²·R·e_F, which needs neither the
/// division that normalises q nor the other six entries of R: with v = (x, y, z),
/// |q|²·R[F][F] = w² + v_F² − v_a² − v_b² (a, b the other two axes) and, for r ≠ F,
/// |q|²·R[r][F] = 2(v_r·v_F ± w·v_t), t the third axis, + where r follows F (r = F + 1 mod 3).
/// Looking straight along ±P (gimbal lock) the pan comes from the head's roll, as in
/// leading_euler_angles, which that rare case goes through.
template <typename T>
[[nodiscard]] pan_tilt_angles<T> pan_tilt_from(quat<T> q, int pan_axis, int tilt_axis) noexcept {
    const int i = pan_axis;
    const int j = tilt_axis;
    const int k = 3 - i - j; // forward
    const int s = (j == (i + 1) % 3) ? 1 : -1;
    const T v[3] = {q.x, q.y, q.z};
    auto off_diagonal = [&](int r) {
        const int t = 3 - r - k;
        const T wv = q.w * v[t];
        const T rk = v[r] * v[k];
        const T half = r == (k + 1) % 3 ? rk + wv : rk - wv;
        return half + half;
    };
    const T f_i = off_diagonal(i);
    const T f_j = off_diagonal(j);
    const T ww = q.w * q.w, kk = v[k] * v[k], ii = v[i] * v[i], jj = v[j] * v[j];
    const T f_k = ww + kk - ii - jj;
    const T cos_b = hypot(f_j, f_k); // |q|²·cos(tilt)
    const T n2 = ww + kk + ii + jj;
    if (!(cos_b > scalar_traits<T>::gimbal_threshold() * (n2 > T(1) ? n2 : T(1)))) {
        const euler_leading<T> e = leading_euler_angles(to_matrix(q), pan_tilt_order(pan_axis, tilt_axis));
        return {e.a1, e.a2};
    }
    return {atan2(s > 0 ? -f_j : f_j, f_k), atan2(s > 0 ? f_i : -f_i, cos_b)};
}

/// The angle equal to `wrapped` modulo a whole turn that is nearest `previous`: a continuous pan
/// never swings the long way round when the show crosses ±180°. (Mechanical limits are applied
/// after.) Radians by default; `half_turn` 180 takes degrees.
template <typename T>
[[nodiscard]] T continuous_angle(T previous, T wrapped, T half_turn = from_double<T>(3.141592653589793)) noexcept {
    const T turn = half_turn + half_turn;
    T a = wrapped;
    while (a - previous > half_turn) {
        a = a - turn;
    }
    while (previous - a > half_turn) {
        a = a + turn;
    }
    return a;
}

} // namespace kr::core
