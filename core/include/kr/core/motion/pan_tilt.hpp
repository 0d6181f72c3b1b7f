// A pan-tilt head as a rotation: R = R_P(pan) · R_T(tilt), the pan axis P fixed to the base
// (usually Z, vertical), the tilt axis T carried by the pan stage (usually Y, sideways), and the
// head looking along the third axis F (X for a Z/Y rig). A show's orientation may also roll the
// head about F, which a pan-tilt cannot do: the decomposition keeps where the head LOOKS — the
// forward vector R·e_F — and drops roll.
//
// With the Euler convention of euler.hpp this is the first two angles of order P,T,F. Tilt is
// in [−π/2, π/2]; pan in (−π, π]; looking straight along ±P (tilt = ±π/2) pan is undefined and
// is returned as 0 (continuous_angle then keeps the previous pan).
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
template <typename T>
[[nodiscard]] pan_tilt_angles<T> pan_tilt_from(quat<T> q, int pan_axis, int tilt_axis) noexcept {
    const euler_leading<T> e = leading_euler_angles(to_matrix(q), pan_tilt_order(pan_axis, tilt_axis));
    return {e.a1, e.a2};
}

/// The angle equal to `wrapped` modulo 2π that is nearest `previous`: a continuous pan never
/// swings the long way round when the show crosses ±180°. (Mechanical limits are applied after.)
template <typename T>
[[nodiscard]] T continuous_angle(T previous, T wrapped) noexcept {
    const T two_pi = from_double<T>(6.283185307179586);
    const T pi = from_double<T>(3.141592653589793);
    T a = wrapped;
    while (a - previous > pi) {
        a = a - two_pi;
    }
    while (previous - a > pi) {
        a = a + two_pi;
    }
    return a;
}

} // namespace kr::core
