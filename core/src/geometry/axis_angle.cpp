#include "kr/core/geometry/axis_angle.hpp"

#include "kr/core/geometry/instantiate.hpp"

namespace kr::core {

template <typename T>
quat<T> from_axis_angle(vec3<T> axis, T angle) noexcept {
    const T n = length(axis);
    if (!(n > scalar_traits<T>::tiny())) {
        return quat<T>::identity();
    }
    const T half = angle * from_double<T>(0.5);
    const T s = sin(half);
    return {cos(half), axis.x / n * s, axis.y / n * s, axis.z / n * s};
}

template <typename T>
axis_angle<T> to_axis_angle(quat<T> q) noexcept {
    // Choose the representative with w >= 0 so the angle is in [0, π].
    if (q.w < T(0)) {
        q = -q;
    }
    const vec3<T> v = q.vec();
    const T vn = length(v);
    if (!(vn > scalar_traits<T>::tiny())) {
        return {};
    }
    return {{v.x / vn, v.y / vn, v.z / vn}, T(2) * atan2(vn, q.w)};
}

#define KR_INSTANTIATE(T)                                                                                              \
    template quat<T> from_axis_angle(vec3<T>, T) noexcept;                                                             \
    template axis_angle<T> to_axis_angle(quat<T>) noexcept;
KR_FOR_EACH_GEOMETRY_SCALAR(KR_INSTANTIATE)
#undef KR_INSTANTIATE

} // namespace kr::core
