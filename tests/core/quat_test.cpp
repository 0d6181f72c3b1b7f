// Quaternion algebra against GLM and Eigen on fixed-seed random and edge-case inputs.
#include "oracle.hpp"

namespace {
using namespace kr::core;
using namespace kr::test;

constexpr int random_cases = 2000;

quat<double> random_quat(test_rng& rng, double scale) {
    return {rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale),
            rng.uniform(-scale, scale)};
}

TEST(Quat, SumAndHamiltonProductMatchGlmAndEigen) {
    test_rng rng(11);
    for (int n = 0; n < random_cases; ++n) {
        const quat<double> a = random_quat(rng, 3), b = random_quat(rng, 3);
        expect_quat_near(a * b, to_glm(a) * to_glm(b), 1e-12);
        expect_quat_near(a * b, to_eigen(a) * to_eigen(b), 1e-12);
        const Eigen::Quaterniond sum(to_eigen(a).coeffs() + to_eigen(b).coeffs());
        expect_quat_near(a + b, sum, 1e-15);
    }
}

TEST(Quat, ProductDoesNotCommute) {
    // The classic misprint flips the cross-product sign, which makes the product commute.
    const quat<double> i{0, 1, 0, 0}, j{0, 0, 1, 0};
    expect_quat_near(i * j, glm::dquat(0, 0, 0, 1), 0);
    expect_quat_near(j * i, glm::dquat(0, 0, 0, -1), 0);
}

TEST(Quat, ConjugateNormNormalizeInverseMatchOracles) {
    test_rng rng(12);
    for (int n = 0; n < random_cases; ++n) {
        const quat<double> q = random_quat(rng, 5);
        expect_quat_near(conjugate(q), glm::conjugate(to_glm(q)), 0);
        EXPECT_NEAR(norm(q), to_eigen(q).norm(), 1e-14);
        EXPECT_NEAR(norm(q), glm::length(to_glm(q)), 1e-14);
        expect_quat_near(normalized(q), to_eigen(q).normalized(), 1e-15);
        expect_quat_near(inverse(q), glm::inverse(to_glm(q)), 1e-14);
        expect_quat_near(inverse(q), to_eigen(q).inverse(), 1e-14);
        // q·q⁻¹ = 1 for a non-unit q.
        const quat<double> one = q * inverse(q);
        EXPECT_NEAR(one.w, 1, 1e-14);
        EXPECT_NEAR(std::abs(one.x) + std::abs(one.y) + std::abs(one.z), 0, 1e-14);
    }
}

TEST(Quat, NormalizeAndInverseOfZero) {
    EXPECT_EQ(normalized(quat<double>{0, 0, 0, 0}), quat<double>::identity());
    EXPECT_EQ(inverse(quat<double>{0, 0, 0, 0}), (quat<double>{0, 0, 0, 0}));
}

TEST(Quat, RotateBothFormsMatchGlmAndEigen) {
    test_rng rng(13);
    for (int n = 0; n < random_cases; ++n) {
        const quat<double> q = random_unit_quat(rng);
        const vec3<double> v{rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10)};
        expect_vec_near(rotate(q, v), to_eigen(q) * to_eigen(v), 1e-12);
        expect_vec_near(rotate(q, v), to_glm(q) * to_glm(v), 1e-12);
        expect_vec_near(rotate_sandwich(q, v), to_eigen(q) * to_eigen(v), 1e-12);
        // The sandwich needs no unit quaternion: the scale cancels.
        expect_vec_near(rotate_sandwich(q * 3.5, v), to_eigen(q) * to_eigen(v), 1e-12);
    }
}

TEST(Quat, PlusNinetyAboutZMapsXToY) {
    const double h = std::sqrt(0.5);
    const quat<double> q{h, 0, 0, h};
    expect_vec_near(rotate(q, vec3<double>{1, 0, 0}), Eigen::Vector3d(0, 1, 0), 1e-15);
    const Eigen::Quaterniond e(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
    expect_quat_near(q, e, 1e-15);
}

TEST(Quat, CompositionAppliesRightOperandFirst) {
    test_rng rng(14);
    for (int n = 0; n < random_cases; ++n) {
        const quat<double> a = random_unit_quat(rng), b = random_unit_quat(rng);
        const vec3<double> v{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        expect_vec_near(rotate(a * b, v), to_eigen(a) * (to_eigen(b) * to_eigen(v)), 1e-13);
        // Same order as matrices: R(a·b) = R(a)·R(b).
        expect_matrix_near(to_matrix(a * b), to_eigen(a).toRotationMatrix() * to_eigen(b).toRotationMatrix(), 1e-13);
    }
}

TEST(Quat, CanonicalPicksOneOfPlusMinusQ) {
    test_rng rng(15);
    for (int n = 0; n < random_cases; ++n) {
        const quat<double> q = random_unit_quat(rng);
        const quat<double> c1 = canonical(q), c2 = canonical(-q);
        EXPECT_EQ(c1, c2);
        EXPECT_GE(c1.w, 0);
        // Both represent the same rotation, by Eigen.
        expect_vec_near(rotate(c1, vec3<double>{1, 2, 3}), to_eigen(q) * Eigen::Vector3d(1, 2, 3), 1e-13);
    }
    EXPECT_EQ(canonical(quat<double>{0, -1, 0, 0}), (quat<double>{0, 1, 0, 0}));
    EXPECT_EQ(canonical(quat<double>{0, 0, 0, -1}), (quat<double>{0, 0, 0, 1}));
    EXPECT_EQ(canonical(quat<double>{0, 0, -0.6, 0.8}), (quat<double>{0, 0, 0.6, -0.8}));
}

TEST(Quat, FloatAndFixedProductsAgreeWithGlm) {
    test_rng rng(16);
    for (int n = 0; n < random_cases; ++n) {
        const quat<double> a = random_unit_quat(rng), b = random_unit_quat(rng);
        const glm::dquat ref = to_glm(a) * to_glm(b);
        expect_quat_near(as_double(from_double_quat<float>(a) * from_double_quat<float>(b)), ref, 5e-7);
        // Each of the 4 products per component rounds once (½ LSB) after inputs rounded (½ LSB).
        expect_quat_near(as_double(from_double_quat<q16_16>(a) * from_double_quat<q16_16>(b)), ref,
                         8 * std::ldexp(1.0, -16));
        expect_quat_near(as_double(from_double_quat<q3_29>(a) * from_double_quat<q3_29>(b)), ref,
                         8 * std::ldexp(1.0, -29));
    }
}

} // namespace
