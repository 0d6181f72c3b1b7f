// Quaternion ↔ axis–angle against Eigen's AngleAxis and GLM's angleAxis, including tiny angles
// and half turns where the textbook acos/asin forms lose precision.
#include "oracle.hpp"

#include "kr/core/geometry/axis_angle.hpp"

namespace {
using namespace kr::core;
using namespace kr::test;

vec3<double> random_axis(test_rng& rng) {
    vec3<double> v;
    do {
        v = {rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
    } while (length(v) < 0.1 || length(v) > 1);
    return v;
}

TEST(AxisAngle, FromAxisAngleMatchesEigenAndGlm) {
    test_rng rng(31);
    for (int n = 0; n < 2000; ++n) {
        const vec3<double> axis = random_axis(rng); // not unit: from_axis_angle normalises
        const double angle = rng.uniform(-2 * M_PI, 2 * M_PI);
        const quat<double> q = from_axis_angle(axis, angle);
        const Eigen::Quaterniond e(Eigen::AngleAxisd(angle, to_eigen(axis).normalized()));
        expect_quat_near(q, e, 1e-15);
        expect_quat_near(q, glm::angleAxis(angle, glm::normalize(to_glm(axis))), 1e-15);
    }
}

TEST(AxisAngle, PositiveAngleIsCounterClockwiseAboutAxis) {
    // +90° about +X takes +Y to +Z (right-hand rule), as Eigen says.
    const quat<double> q = from_axis_angle(vec3<double>{1, 0, 0}, M_PI / 2);
    const Eigen::Vector3d ref = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY();
    expect_vec_near(rotate(q, vec3<double>{0, 1, 0}), ref, 1e-15);
    expect_vec_near(rotate(q, vec3<double>{0, 1, 0}), Eigen::Vector3d(0, 0, 1), 1e-15);
}

TEST(AxisAngle, ToAxisAngleMatchesEigen) {
    test_rng rng(32);
    std::vector<quat<double>> inputs = edge_quats();
    for (int n = 0; n < 2000; ++n) {
        inputs.push_back(random_unit_quat(rng));
    }
    for (const auto& q : inputs) {
        const axis_angle<double> aa = to_axis_angle(q);
        const Eigen::AngleAxisd e(to_eigen(q));
        EXPECT_GE(aa.angle, 0.0);
        EXPECT_LE(aa.angle, M_PI);
        EXPECT_NEAR(aa.angle, e.angle(), 1e-15 * (1 + e.angle()));
        if (e.angle() > 0) {
            expect_vec_near(aa.axis, e.axis(), 1e-12);
        }
        // Rebuilding gives the same rotation.
        expect_same_rotation(from_axis_angle(aa.axis, aa.angle), to_eigen(q), 1e-15);
    }
}

TEST(AxisAngle, TinyAnglesKeepFullPrecision) {
    for (double angle : {1e-9, 1e-12, 3e-15}) {
        const quat<double> q = from_axis_angle(vec3<double>{0, 0, 1}, angle);
        const axis_angle<double> aa = to_axis_angle(q);
        EXPECT_NEAR(aa.angle, angle, angle * 1e-12);
        expect_vec_near(aa.axis, Eigen::Vector3d(0, 0, 1), 1e-12);
        // 2·acos(w) would return 0 here: cos(5e-10) rounds to exactly 1.
        EXPECT_EQ(2 * std::acos(q.w), 0.0);
    }
}

TEST(AxisAngle, HalfTurnsAndBeyond) {
    for (double angle : {M_PI, M_PI - 1e-9, M_PI + 1e-9, 1.5 * M_PI}) {
        const vec3<double> axis{0.48, -0.6, 0.64};
        const quat<double> q = from_axis_angle(axis, angle);
        const axis_angle<double> aa = to_axis_angle(q);
        const Eigen::AngleAxisd e(to_eigen(q));
        EXPECT_NEAR(aa.angle, e.angle(), 1e-14);
        expect_vec_near(aa.axis, e.axis(), 1e-12);
    }
}

TEST(AxisAngle, IdentityAndZeroAxis) {
    const axis_angle<double> aa = to_axis_angle(quat<double>::identity());
    EXPECT_EQ(aa.angle, 0.0);
    EXPECT_EQ(aa.axis, (vec3<double>{1, 0, 0}));
    EXPECT_EQ(from_axis_angle(vec3<double>{0, 0, 0}, 1.0), quat<double>::identity());
}

TEST(AxisAngle, FixedPointWithinBoundsOfDouble) {
    test_rng rng(33);
    for (int n = 0; n < 2000; ++n) {
        const vec3<double> axis = random_axis(rng);
        const double angle = rng.uniform(-3, 3);
        const Eigen::Quaterniond e(Eigen::AngleAxisd(angle, to_eigen(axis).normalized()));
        const quat<q16_16> q16 = from_axis_angle(from_double_vec<q16_16>(axis), q16_16::from_double(angle));
        const quat<q3_29> q29 = from_axis_angle(from_double_vec<q3_29>(axis), q3_29::from_double(angle));
        expect_same_rotation(as_double(q16), e, 64 * std::ldexp(1.0, -16));
        expect_same_rotation(as_double(q29), e, 64 * std::ldexp(1.0, -29));
        const axis_angle<q3_29> back = to_axis_angle(q29);
        expect_same_rotation(from_axis_angle(as_double(back.axis), to_double(back.angle)), e,
                             64 * std::ldexp(1.0, -29));
    }
}

} // namespace
