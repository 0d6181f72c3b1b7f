// Quaternion ↔ matrix against Eigen and GLM, for random rotations and every kind of trace.
#include "oracle.hpp"

namespace {
using namespace kr::core;
using namespace kr::test;

TEST(RotationMatrix, ToMatrixMatchesEigenAndGlm) {
    test_rng rng(21);
    for (int n = 0; n < 2000; ++n) {
        const quat<double> q = random_unit_quat(rng);
        expect_matrix_near(to_matrix(q), to_eigen(q).toRotationMatrix(), 1e-14);
        expect_matrix_near_glm(to_matrix(q), glm::mat3_cast(to_glm(q)), 1e-14);
    }
    for (const auto& q : edge_quats()) {
        expect_matrix_near(to_matrix(q), to_eigen(q).toRotationMatrix(), 1e-14);
    }
}

TEST(RotationMatrix, ToMatrixOfNonUnitQuaternionIsARotation) {
    test_rng rng(22);
    for (int n = 0; n < 500; ++n) {
        const quat<double> q = random_unit_quat(rng);
        expect_matrix_near(to_matrix(q * 0.01), to_eigen(q).toRotationMatrix(), 1e-13);
        expect_matrix_near(to_matrix(q * 40.0), to_eigen(q).toRotationMatrix(), 1e-13);
    }
}

TEST(RotationMatrix, ToQuatMatchesEigenForEveryTrace) {
    test_rng rng(23);
    std::vector<quat<double>> inputs = edge_quats();
    for (int n = 0; n < 2000; ++n) {
        inputs.push_back(random_unit_quat(rng));
    }
    for (const auto& q : inputs) {
        const Eigen::Matrix3d m = to_eigen(q).toRotationMatrix();
        mat3<double> ours;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                ours.m[i][j] = m(i, j);
            }
        }
        const quat<double> back = to_quat(ours);
        expect_same_rotation(back, Eigen::Quaterniond(m), 1e-14);
        EXPECT_NEAR(norm(back), 1.0, 1e-15);
        EXPECT_GE(back.w, 0.0);
        // And GLM's own conversion agrees as a rotation.
        glm::dmat3 g;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                g[j][i] = m(i, j);
            }
        }
        const glm::dquat gq = glm::quat_cast(g);
        EXPECT_NEAR(std::abs(glm::dot(gq, to_glm(back))), 1.0, 1e-13);
    }
}

TEST(RotationMatrix, FixedPointWithinBoundsOfDouble) {
    test_rng rng(24);
    for (int n = 0; n < 2000; ++n) {
        const quat<double> q = random_unit_quat(rng);
        const Eigen::Matrix3d ref = to_eigen(q).toRotationMatrix();
        // Inputs rounded to ½ LSB, ~a dozen rounded products: 8 LSB covers it.
        const mat3<q16_16> m16 = to_matrix(from_double_quat<q16_16>(q));
        const mat3<q3_29> m29 = to_matrix(from_double_quat<q3_29>(q));
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                EXPECT_NEAR(to_double(m16.m[i][j]), ref(i, j), 8 * std::ldexp(1.0, -16));
                EXPECT_NEAR(to_double(m29.m[i][j]), ref(i, j), 8 * std::ldexp(1.0, -29));
            }
        }
        mat3<q3_29> in;
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                in.m[i][j] = q3_29::from_double(ref(i, j));
            }
        }
        expect_same_rotation(as_double(to_quat(in)), to_eigen(q), 1e-15 + 64 * std::ldexp(1.0, -29));
    }
}

} // namespace
