#include "kr/core/geometry/rotation_matrix.hpp"

#include "kr/core/geometry/instantiate.hpp"

namespace kr::core {

template <typename T>
mat3<T> to_matrix(quat<T> q) noexcept {
    const T n2 = norm_squared(q);
    if (!(n2 > scalar_traits<T>::tiny())) {
        return mat3<T>::identity();
    }
    // s = 2/|q|² folds the normalisation into the usual unit-quaternion formula.
    const T s = T(2) / n2;
    const T xs = q.x * s, ys = q.y * s, zs = q.z * s;
    const T wx = q.w * xs, wy = q.w * ys, wz = q.w * zs;
    const T xx = q.x * xs, xy = q.x * ys, xz = q.x * zs;
    const T yy = q.y * ys, yz = q.y * zs, zz = q.z * zs;
    const T one(1);
    mat3<T> r;
    r.m[0][0] = one - (yy + zz);
    r.m[0][1] = xy - wz;
    r.m[0][2] = xz + wy;
    r.m[1][0] = xy + wz;
    r.m[1][1] = one - (xx + zz);
    r.m[1][2] = yz - wx;
    r.m[2][0] = xz - wy;
    r.m[2][1] = yz + wx;
    r.m[2][2] = one - (xx + yy);
    return r;
}

template <typename T>
quat<T> to_quat(const mat3<T>& r) noexcept {
    // Quarter-scaled so that fixed formats with a range of ±4 never overflow (1 + trace ≤ 4).
    const T q = from_double<T>(0.25);
    const T d0 = q * r.m[0][0], d1 = q * r.m[1][1], d2 = q * r.m[2][2];
    const T w2 = q + d0 + d1 + d2; // = w²
    const T x2 = q + d0 - d1 - d2; // = x²
    const T y2 = q - d0 + d1 - d2; // = y²
    const T z2 = q - d0 - d1 + d2; // = z²

    quat<T> out;
    if (w2 >= x2 && w2 >= y2 && w2 >= z2) {
        const T w = sqrt(w2);
        out = {w, q * (r.m[2][1] - r.m[1][2]) / w, q * (r.m[0][2] - r.m[2][0]) / w, q * (r.m[1][0] - r.m[0][1]) / w};
    } else if (x2 >= y2 && x2 >= z2) {
        const T x = sqrt(x2);
        out = {q * (r.m[2][1] - r.m[1][2]) / x, x, q * (r.m[0][1] + r.m[1][0]) / x, q * (r.m[0][2] + r.m[2][0]) / x};
    } else if (y2 >= z2) {
        const T y = sqrt(y2);
        out = {q * (r.m[0][2] - r.m[2][0]) / y, q * (r.m[0][1] + r.m[1][0]) / y, y, q * (r.m[1][2] + r.m[2][1]) / y};
    } else {
        const T z = sqrt(z2);
        out = {q * (r.m[1][0] - r.m[0][1]) / z, q * (r.m[0][2] + r.m[2][0]) / z, q * (r.m[1][2] + r.m[2][1]) / z, z};
    }
    return canonical(normalized(out));
}

#define KR_INSTANTIATE(T)                                                                                              \
    template mat3<T> to_matrix(quat<T>) noexcept;                                                                      \
    template quat<T> to_quat(const mat3<T>&) noexcept;
KR_FOR_EACH_GEOMETRY_SCALAR(KR_INSTANTIATE)
#undef KR_INSTANTIATE

} // namespace kr::core
