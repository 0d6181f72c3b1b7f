// Pan-tilt decomposition: the angles re-aim the head where the show's orientation aims it
// (checked with Eigen), roll is dropped, and a continuous pan never takes the long way round.
#include "oracle.hpp"

#include <algorithm>
#include <cstdio>

#include "kr/core/motion/pan_tilt.hpp"

namespace {
using namespace kr::core;
using namespace kr::test;

TEST(PanTilt, AnglesAimTheHeadWhereTheOrientationAims) {
    test_rng rng(71);
    const int rigs[][3] = {{2, 1, 0}, {2, 0, 1}, {1, 0, 2}, {1, 2, 0}, {0, 1, 2}, {0, 2, 1}}; // pan, tilt, forward
    for (const auto& rig : rigs) {
        for (int n = 0; n < 500; ++n) {
            const quat<double> q = random_unit_quat(rng);
            const auto a = pan_tilt_from(q, rig[0], rig[1]);
            const Eigen::Vector3d forward = to_eigen(q) * Eigen::Vector3d::Unit(rig[2]);
            const Eigen::Vector3d aimed =
                Eigen::AngleAxisd(a.pan, Eigen::Vector3d::Unit(rig[0])) *
                (Eigen::AngleAxisd(a.tilt, Eigen::Vector3d::Unit(rig[1])) * Eigen::Vector3d::Unit(rig[2]));
            EXPECT_NEAR((aimed - forward).norm(), 0, 1e-12);
            EXPECT_GE(a.tilt, -M_PI / 2);
            EXPECT_LE(a.tilt, M_PI / 2);
        }
    }
}

// The fixed-point decomposition (Q3.29, what a microcontroller's pan-tilt output runs): the same
// aim within 2e-8 rad, for unit quaternions and for ones a fit's rounding leaves off unit length
// (the forward vector is taken unnormalised: atan2 and the hypotenuse need only ratios).
TEST(PanTilt, FixedPointAimsWhereTheOrientationAims) {
    test_rng rng(72);
    const int rigs[][3] = {{2, 1, 0}, {2, 0, 1}, {1, 0, 2}, {1, 2, 0}, {0, 1, 2}, {0, 2, 1}}; // pan, tilt, forward
    double worst = 0;
    for (const auto& rig : rigs) {
        for (int n = 0; n < 2000; ++n) {
            const quat<double> u = random_unit_quat(rng);
            const double scale = 1 + rng.uniform(-1e-3, 1e-3);
            const quat<q3_29> q{from_double<q3_29>(u.w * scale), from_double<q3_29>(u.x * scale),
                                from_double<q3_29>(u.y * scale), from_double<q3_29>(u.z * scale)};
            const auto a = pan_tilt_from(q, rig[0], rig[1]);
            const Eigen::Vector3d forward = to_eigen(u) * Eigen::Vector3d::Unit(rig[2]);
            const Eigen::Vector3d aimed =
                Eigen::AngleAxisd(a.pan.to_double(), Eigen::Vector3d::Unit(rig[0])) *
                (Eigen::AngleAxisd(a.tilt.to_double(), Eigen::Vector3d::Unit(rig[1])) * Eigen::Vector3d::Unit(rig[2]));
            const double off = (aimed - forward).norm(); // radians, for small errors
            worst = std::max(worst, off);
            ASSERT_LT(off, 2e-8) << "rig " << rig[0] << rig[1] << " q " << u.w << " " << u.x << " " << u.y << " "
                                 << u.z;
        }
    }
    std::printf("  Q3.29 pan-tilt: worst aim error %.3g rad\n", worst);
}

// Looking straight along the pan axis (tilt ±90°, gimbal lock) the pan is the head's roll there,
// as leading_euler_angles gives it, in double and fixed point alike.
TEST(PanTilt, LookingAlongThePanAxisTakesThePanFromTheRoll) {
    for (const double tilt : {M_PI / 2, -M_PI / 2}) {
        const quat<double> q = from_euler(euler_order::zyx, vec3<double>{0.7, tilt, 0.0});
        const auto a = pan_tilt_from(q, 2, 1);
        const euler_leading<double> e = leading_euler_angles(to_matrix(q), euler_order::zyx);
        EXPECT_DOUBLE_EQ(a.pan, e.a1);
        EXPECT_NEAR(a.tilt, tilt, 1e-7);
        const quat<q3_29> f{from_double<q3_29>(q.w), from_double<q3_29>(q.x), from_double<q3_29>(q.y),
                            from_double<q3_29>(q.z)};
        const auto b = pan_tilt_from(f, 2, 1);
        const euler_leading<q3_29> g = leading_euler_angles(to_matrix(f), euler_order::zyx);
        EXPECT_EQ(b.pan.raw(), g.a1.raw());
        EXPECT_NEAR(b.tilt.to_double(), tilt, 1e-4);
    }
}

TEST(PanTilt, RollIsDropped) {
    // Pan 40°, tilt −15°, then a roll of 70° about the forward axis: same pan and tilt.
    const quat<double> q =
        from_euler(euler_order::zyx, vec3<double>{40 * M_PI / 180, -15 * M_PI / 180, 70 * M_PI / 180});
    const auto a = pan_tilt_from(q, 2, 1);
    EXPECT_NEAR(a.pan, 40 * M_PI / 180, 1e-12);
    EXPECT_NEAR(a.tilt, -15 * M_PI / 180, 1e-12);
}

TEST(PanTilt, ContinuousPanNeverTakesTheLongWay) {
    // The show turns from 170° through 180° to −170°: the pan goes on to 190°, not back.
    EXPECT_NEAR(continuous_angle(170 * M_PI / 180, -170 * M_PI / 180), 190 * M_PI / 180, 1e-12);
    EXPECT_NEAR(continuous_angle(-170 * M_PI / 180, 170 * M_PI / 180), -190 * M_PI / 180, 1e-12);
    EXPECT_NEAR(continuous_angle(3 * M_PI, -M_PI / 2), 3.5 * M_PI, 1e-12); // several turns in
    EXPECT_NEAR(continuous_angle(0.1, 0.2), 0.2, 1e-15);
}

} // namespace
