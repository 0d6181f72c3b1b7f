// Pan-tilt decomposition: the angles re-aim the head where the show's orientation aims it
// (checked with Eigen), roll is dropped, and a continuous pan never takes the long way round.
#include "oracle.hpp"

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
