// Quaternion ↔ axis–angle. A positive angle turns counter-clockwise when the axis points at the
// viewer (right-hand rule), the same sense as quat's active rotations.
#pragma once

#include "kr/core/geometry/quat.hpp"

namespace kr::core {

template <typename T>
struct axis_angle {
    vec3<T> axis{T(1), T(0), T(0)}; ///< unit length
    T angle{};                      ///< radians
};

/// [cos(θ/2), sin(θ/2)·axis/|axis|]. A zero axis has no direction and gives the identity.
template <typename T>
[[nodiscard]] quat<T> from_axis_angle(vec3<T> axis, T angle) noexcept;

/// Axis and angle θ ∈ [0, π] of any non-zero q (its scale cancels). θ = 2·atan2(|v|, |w|),
/// which stays accurate near 0 (unlike 2·acos(w)) and near π (unlike 2·asin(|v|)). For the
/// identity (|v| = 0) the axis is +X and θ = 0.
template <typename T>
[[nodiscard]] axis_angle<T> to_axis_angle(quat<T> q) noexcept;

} // namespace kr::core
