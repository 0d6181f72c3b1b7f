// Euler angles, all 12 orders, against GLM's eulerAngleABC builders and Eigen's eulerAngles.
#include "oracle.hpp"

namespace {
using namespace kr::core;
using namespace kr::test;

using glm_builder = glm::dmat4 (*)(const double&, const double&, const double&);

// GLM builds R = R_A(t1)·R_B(t2)·R_C(t3) as eulerAngleABC(t1, t2, t3), the same convention.
glm_builder glm_builder_for(euler_order order) {
    switch (order) {
    case euler_order::xyz: return glm::eulerAngleXYZ<double>;
    case euler_order::xzy: return glm::eulerAngleXZY<double>;
    case euler_order::yxz: return glm::eulerAngleYXZ<double>;
    case euler_order::yzx: return glm::eulerAngleYZX<double>;
    case euler_order::zxy: return glm::eulerAngleZXY<double>;
    case euler_order::zyx: return glm::eulerAngleZYX<double>;
    case euler_order::xyx: return glm::eulerAngleXYX<double>;
    case euler_order::xzx: return glm::eulerAngleXZX<double>;
    case euler_order::yxy: return glm::eulerAngleYXY<double>;
    case euler_order::yzy: return glm::eulerAngleYZY<double>;
    case euler_order::zxz: return glm::eulerAngleZXZ<double>;
    case euler_order::zyz: return glm::eulerAngleZYZ<double>;
    }
    return nullptr;
}

Eigen::Vector3d unit_axis(int a) { return Eigen::Vector3d::Unit(a); }

Eigen::Quaterniond eigen_from_euler(euler_order order, vec3<double> e) {
    const euler_axes ax = axes_of(order);
    return Eigen::AngleAxisd(e.x, unit_axis(ax.first)) * Eigen::AngleAxisd(e.y, unit_axis(ax.second)) *
           Eigen::AngleAxisd(e.z, unit_axis(ax.third));
}

double wrap(double a) {
    while (a > M_PI)
        a -= 2 * M_PI;
    while (a <= -M_PI)
        a += 2 * M_PI;
    return a;
}

// Eigen returns its own canonical triple (first angle in [0, π]); map it to ours: the other
// solution of a Tait–Bryan triple is (a + π, π − b, c + π), of a proper one (a + π, −b, c + π).
Eigen::Vector3d eigen_in_our_range(euler_order order, Eigen::Vector3d e) {
    const bool flip = is_proper(order) ? e[1] < 0 : std::abs(wrap(e[1])) > M_PI / 2;
    if (flip) {
        e = Eigen::Vector3d(e[0] + M_PI, is_proper(order) ? -e[1] : M_PI - e[1], e[2] + M_PI);
    }
    return Eigen::Vector3d(wrap(e[0]), wrap(e[1]), wrap(e[2]));
}

class EulerOrder : public ::testing::TestWithParam<euler_order> {};

TEST_P(EulerOrder, FromEulerMatchesGlmAndEigen) {
    const euler_order order = GetParam();
    test_rng rng(41 + static_cast<int>(order));
    for (int n = 0; n < 1000; ++n) {
        const vec3<double> e{rng.uniform(-M_PI, M_PI), rng.uniform(-M_PI, M_PI), rng.uniform(-M_PI, M_PI)};
        const quat<double> q = from_euler(order, e);
        expect_quat_near(q, eigen_from_euler(order, e), 1e-14);
        const glm::dmat4 g = glm_builder_for(order)(e.x, e.y, e.z);
        expect_matrix_near_glm(to_matrix(q), glm::dmat3(g), 1e-14);
    }
}

TEST_P(EulerOrder, ToEulerMatchesEigenAwayFromLock) {
    const euler_order order = GetParam();
    const euler_axes ax = axes_of(order);
    test_rng rng(53 + static_cast<int>(order));
    for (int n = 0; n < 1000; ++n) {
        const quat<double> q = random_unit_quat(rng);
        const vec3<double> ours = to_euler(q, order);
        // Ranges of the convention.
        if (is_proper(order)) {
            EXPECT_GE(ours.y, 0.0);
            EXPECT_LE(ours.y, M_PI);
        } else {
            EXPECT_GE(ours.y, -M_PI / 2);
            EXPECT_LE(ours.y, M_PI / 2);
        }
        for (double a : {ours.x, ours.z}) {
            EXPECT_GT(a, -M_PI);
            EXPECT_LE(a, M_PI);
        }
        const Eigen::Vector3d ref =
            eigen_in_our_range(order, to_eigen(q).toRotationMatrix().eulerAngles(ax.first, ax.second, ax.third));
        const double lock_distance = is_proper(order) ? std::sin(ours.y) : std::cos(ours.y);
        if (lock_distance > 1e-3) {
            EXPECT_NEAR(wrap(ours.x - ref[0]), 0, 1e-11);
            EXPECT_NEAR(wrap(ours.y - ref[1]), 0, 1e-11);
            EXPECT_NEAR(wrap(ours.z - ref[2]), 0, 1e-11);
        }
        expect_same_rotation(from_euler(order, ours), to_eigen(q), 1e-14);
    }
}

TEST_P(EulerOrder, NearAndAtGimbalLockRebuildsTheRotation) {
    const euler_order order = GetParam();
    const double lock = is_proper(order) ? 0.0 : M_PI / 2;
    const double other_lock = is_proper(order) ? M_PI : -M_PI / 2;
    test_rng rng(67 + static_cast<int>(order));
    for (double mid : {lock, lock + 1e-6, lock - 1e-6, other_lock, other_lock + 1e-6, other_lock - 1e-6, lock + 1e-12,
                       other_lock - 1e-12}) {
        for (int n = 0; n < 50; ++n) {
            const vec3<double> e{rng.uniform(-M_PI, M_PI), mid, rng.uniform(-M_PI, M_PI)};
            const Eigen::Quaterniond ref = eigen_from_euler(order, e);
            const quat<double> q{ref.w(), ref.x(), ref.y(), ref.z()};
            const vec3<double> back = to_euler(q, order);
            expect_same_rotation(from_euler(order, back), ref, 1e-12);
            expect_same_rotation(as_double(from_euler(order, to_euler(from_double_quat<float>(q), order))), ref, 2e-5);
        }
    }
    // Exactly at lock the whole rotation goes into the first angle: the third is 0.
    const vec3<double> at = to_euler(from_euler(order, vec3<double>{0.5, lock, 0.25}), order);
    EXPECT_NEAR(at.z, 0.0, 1e-12);
}

TEST_P(EulerOrder, FixedPointWithinBoundsOfDouble) {
    const euler_order order = GetParam();
    test_rng rng(79 + static_cast<int>(order));
    for (int n = 0; n < 300; ++n) {
        const vec3<double> e{rng.uniform(-3, 3), rng.uniform(-1.4, 1.4) + (is_proper(order) ? 1.57 : 0),
                             rng.uniform(-3, 3)};
        const Eigen::Quaterniond ref = eigen_from_euler(order, e);
        expect_same_rotation(as_double(from_euler(order, from_double_vec<q16_16>(e))), ref, 64 * std::ldexp(1.0, -16));
        expect_same_rotation(as_double(from_euler(order, from_double_vec<q3_29>(e))), ref, 64 * std::ldexp(1.0, -29));
        const quat<double> q{ref.w(), ref.x(), ref.y(), ref.z()};
        const vec3<double> exact = to_euler(q, order);
        const vec3<double> f29 = as_double(to_euler(from_double_quat<q3_29>(q), order));
        EXPECT_NEAR(wrap(f29.x - exact.x), 0, 1e-6);
        EXPECT_NEAR(wrap(f29.y - exact.y), 0, 1e-6);
        EXPECT_NEAR(wrap(f29.z - exact.z), 0, 1e-6);
    }
}

INSTANTIATE_TEST_SUITE_P(AllTwelve, EulerOrder,
                         ::testing::Values(euler_order::xyz, euler_order::xzy, euler_order::yxz, euler_order::yzx,
                                           euler_order::zxy, euler_order::zyx, euler_order::xyx, euler_order::xzx,
                                           euler_order::yxy, euler_order::yzy, euler_order::zxz, euler_order::zyz),
                         [](const auto& param_info) { return std::string(name_of(param_info.param)); });

TEST(Euler, ZyxIsYawPitchRoll) {
    // Yaw 90° about Z then pitch (about the new Y) 0: +X goes to +Y.
    const quat<double> q = from_euler(euler_order::zyx, vec3<double>{M_PI / 2, 0, 0});
    expect_vec_near(rotate(q, vec3<double>{1, 0, 0}), Eigen::Vector3d(0, 1, 0), 1e-15);
    // Intrinsic: roll about the body X axis after yaw and pitch.
    const vec3<double> e{0.3, -0.2, 0.9};
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(e.x, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e.y, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(e.z, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    expect_matrix_near(to_matrix(from_euler(euler_order::zyx, e)), r, 1e-15);
}

} // namespace
