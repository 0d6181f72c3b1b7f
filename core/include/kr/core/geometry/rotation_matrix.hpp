// Quaternion ↔ rotation matrix (active rotations of column vectors: v' = R v).
#pragma once

#include "kr/core/geometry/mat3.hpp"
#include "kr/core/geometry/quat.hpp"

namespace kr::core {

/// R(q) for any non-zero q: the scale of q cancels (R is built with s = 2/|q|²), so R is a
/// proper rotation even when q is not unit. The zero quaternion gives the identity.
template <typename T>
[[nodiscard]] mat3<T> to_matrix(quat<T> q) noexcept;

/// The unit quaternion of a rotation matrix, robust for every trace (Shepperd's method: the
/// largest of w², x², y², z² is taken from the diagonal, the others from off-diagonal sums, so
/// no square root of a small or negative number is taken). The result is canonical (w ≥ 0)
/// and normalised, which also absorbs small non-orthogonality in R.
template <typename T>
[[nodiscard]] quat<T> to_quat(const mat3<T>& r) noexcept;

} // namespace kr::core
