// Euler angles in all 12 orders, with one explicit convention:
//
//   order "ABC" with angles (a1, a2, a3) means R = R_A(a1) · R_B(a2) · R_C(a3)
//
// i.e. rotations about the body's moving axes in the written order (intrinsic), or equally
// about fixed axes in the reverse order. "ZYX" is yaw, pitch, roll. R_A(θ) is the active
// right-handed rotation by θ about axis A (see quat.hpp).
//
// Extraction returns a2 ∈ [−π/2, π/2] for the six Tait–Bryan orders (all axes different) and
// a2 ∈ [0, π] for the six proper orders (first axis = last axis); a1, a3 ∈ (−π, π].
// At gimbal lock (cos a2 = 0 for Tait–Bryan, sin a2 = 0 for proper) only a1 ± a3 is defined:
// the extraction puts the whole rotation into a1 and returns a3 = 0. Near lock a1 is taken
// from the matrix as usual and a3 is then solved given a1, so the triple rebuilds the same
// rotation on both sides of the threshold.
#pragma once

#include <cstdint>

#include "kr/core/geometry/mat3.hpp"
#include "kr/core/geometry/quat.hpp"

namespace kr::core {

// clang-format off
enum class euler_order : std::uint8_t {
    xyz, xzy, yxz, yzx, zxy, zyx, // Tait–Bryan
    xyx, xzx, yxy, yzy, zxz, zyz, // proper Euler
};
// clang-format on

inline constexpr int euler_order_count = 12;

/// The three axes (0 = X, 1 = Y, 2 = Z) of an order, first to last.
struct euler_axes {
    std::uint8_t first;
    std::uint8_t second;
    std::uint8_t third;
};

[[nodiscard]] euler_axes axes_of(euler_order order) noexcept;

/// "XYZ", "ZYX", "ZXZ", … (upper case, three letters).
[[nodiscard]] const char* name_of(euler_order order) noexcept;

/// Parses a three-letter order, upper or lower case. Returns false (and leaves `out`
/// untouched) for anything that is not one of the 12 orders.
[[nodiscard]] bool parse_euler_order(const char* text, euler_order& out) noexcept;

[[nodiscard]] constexpr bool is_proper(euler_order order) noexcept {
    return static_cast<std::uint8_t>(order) >= static_cast<std::uint8_t>(euler_order::xyx);
}

/// q = q_A(a1) · q_B(a2) · q_C(a3); angles in radians.
template <typename T>
[[nodiscard]] quat<T> from_euler(euler_order order, vec3<T> angles) noexcept;

/// (a1, a2, a3) of a rotation matrix, in the ranges stated above.
template <typename T>
[[nodiscard]] vec3<T> to_euler(const mat3<T>& r, euler_order order) noexcept;

/// The first two angles of to_euler(r, order), exactly as it gives them, without solving the
/// third (its sine, cosine and arctangent are most of the work on a microcontroller, and a
/// pan-tilt head needs only these two).
template <typename T>
struct euler_leading {
    T a1{};
    T a2{};
};
template <typename T>
[[nodiscard]] euler_leading<T> leading_euler_angles(const mat3<T>& r, euler_order order) noexcept;

/// (a1, a2, a3) of a non-zero quaternion (via its rotation matrix).
template <typename T>
[[nodiscard]] vec3<T> to_euler(quat<T> q, euler_order order) noexcept;

} // namespace kr::core
