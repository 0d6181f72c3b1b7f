// Bridges between keyrig's geometry types and the two independent oracles, GLM and Eigen, plus
// the random and edge-case inputs every oracle test draws from.
#pragma once

#define GLM_ENABLE_EXPERIMENTAL
#include <Eigen/Geometry>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtx/euler_angles.hpp>
#include <gtest/gtest.h>

#include <vector>

#include "kr/core/geometry/euler.hpp"
#include "kr/core/geometry/quat.hpp"
#include "kr/core/geometry/rotation_matrix.hpp"
#include "support/test_rng.hpp"

namespace kr::test {

using kr::core::mat3;
using kr::core::quat;
using kr::core::vec3;

inline glm::dquat to_glm(quat<double> q) { return glm::dquat(q.w, q.x, q.y, q.z); }
inline glm::dvec3 to_glm(vec3<double> v) { return glm::dvec3(v.x, v.y, v.z); }
inline Eigen::Quaterniond to_eigen(quat<double> q) { return Eigen::Quaterniond(q.w, q.x, q.y, q.z); }
inline Eigen::Vector3d to_eigen(vec3<double> v) { return Eigen::Vector3d(v.x, v.y, v.z); }

template <typename T>
quat<double> as_double(quat<T> q) {
    using kr::core::to_double;
    return {to_double(q.w), to_double(q.x), to_double(q.y), to_double(q.z)};
}
template <typename T>
vec3<double> as_double(vec3<T> v) {
    using kr::core::to_double;
    return {to_double(v.x), to_double(v.y), to_double(v.z)};
}
template <typename T>
quat<T> from_double_quat(quat<double> q) {
    using kr::core::from_double;
    return {from_double<T>(q.w), from_double<T>(q.x), from_double<T>(q.y), from_double<T>(q.z)};
}
template <typename T>
vec3<T> from_double_vec(vec3<double> v) {
    using kr::core::from_double;
    return {from_double<T>(v.x), from_double<T>(v.y), from_double<T>(v.z)};
}

inline void expect_quat_near(quat<double> a, glm::dquat b, double tol) {
    EXPECT_NEAR(a.w, b.w, tol);
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}
inline void expect_quat_near(quat<double> a, const Eigen::Quaterniond& b, double tol) {
    EXPECT_NEAR(a.w, b.w(), tol);
    EXPECT_NEAR(a.x, b.x(), tol);
    EXPECT_NEAR(a.y, b.y(), tol);
    EXPECT_NEAR(a.z, b.z(), tol);
}
/// Equal as rotations (q or −q): the angle of a·b⁻¹, by Eigen, is at most `tol` radians.
inline void expect_same_rotation(quat<double> a, const Eigen::Quaterniond& b, double tol) {
    EXPECT_LE(to_eigen(a).normalized().angularDistance(b.normalized()), tol);
}
inline void expect_vec_near(vec3<double> a, const Eigen::Vector3d& b, double tol) {
    EXPECT_NEAR(a.x, b.x(), tol);
    EXPECT_NEAR(a.y, b.y(), tol);
    EXPECT_NEAR(a.z, b.z(), tol);
}
inline void expect_vec_near(vec3<double> a, glm::dvec3 b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}
template <typename M>
void expect_matrix_near(const mat3<double>& a, const M& eigen_matrix, double tol) {
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(a.m[i][j], eigen_matrix(i, j), tol) << "at [" << i << "][" << j << "]";
        }
    }
}
/// GLM matrices are column-major: g[col][row].
inline void expect_matrix_near_glm(const mat3<double>& a, const glm::dmat3& g, double tol) {
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) {
            EXPECT_NEAR(a.m[i][j], g[j][i], tol) << "at [" << i << "][" << j << "]";
        }
    }
}

inline quat<double> random_unit_quat(test_rng& rng) {
    quat<double> q;
    double n2 = 0;
    do {
        q = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        n2 = kr::core::norm_squared(q);
    } while (n2 < 1e-3 || n2 > 1);
    return kr::core::normalized(q);
}

/// Unit quaternions that stress conversions: identity, half turns about axes and diagonals
/// (trace −1, where a naive matrix→quat divides by ~0), tiny angles, and near-half turns.
inline std::vector<quat<double>> edge_quats() {
    const double r = std::sqrt(0.5);
    const double s3 = 1 / std::sqrt(3.0);
    std::vector<quat<double>> out = {
        {1, 0, 0, 0},  {0, 1, 0, 0},  {0, 0, 1, 0},         {0, 0, 0, 1},           {-1, 0, 0, 0},
        {0, r, r, 0},  {0, r, 0, -r}, {0, 0, r, r},         {0, s3, s3, s3},        {r, r, 0, 0},
        {r, 0, -r, 0}, {r, 0, 0, r},  {0.5, 0.5, 0.5, 0.5}, {-0.5, 0.5, -0.5, 0.5},
    };
    for (double angle : {1e-9, 1e-6, 3.141592653589793 - 1e-9, 3.141592653589793 - 1e-6}) {
        for (vec3<double> axis :
             {vec3<double>{1, 0, 0}, vec3<double>{0, 1, 0}, vec3<double>{0, 0, 1}, vec3<double>{s3, -s3, s3}}) {
            const double h = angle / 2;
            out.push_back({std::cos(h), std::sin(h) * axis.x, std::sin(h) * axis.y, std::sin(h) * axis.z});
        }
    }
    return out;
}

} // namespace kr::test
