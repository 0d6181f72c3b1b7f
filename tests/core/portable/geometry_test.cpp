// Geometry properties on every target and every scalar type: defining identities (ij = k,
// +90° about Z maps +X to +Y), round trips, and fixed point against double within stated
// bounds. The oracle comparisons with GLM and Eigen are host-only (tests/core/).
#include "kr/core/geometry/axis_angle.hpp"
#include "kr/core/geometry/euler.hpp"
#include "kr/core/geometry/rotation_matrix.hpp"
#include "kr_test.hpp"
#include "support/test_rng.hpp"

namespace {
using namespace kr::core;

template <typename T>
struct tolerance;
template <>
struct tolerance<float> {
    static constexpr double value = 2e-5;
};
template <>
struct tolerance<double> {
    static constexpr double value = 1e-12;
};
template <>
struct tolerance<q16_16> {
    static constexpr double value = 4e-4;
};
template <>
struct tolerance<q3_29> {
    static constexpr double value = 2e-7;
};

template <typename T>
T c(double v) {
    return from_double<T>(v);
}

template <typename T>
void check_vec(vec3<T> a, double x, double y, double z, double tol) {
    KR_CHECK_NEAR(to_double(a.x), x, tol);
    KR_CHECK_NEAR(to_double(a.y), y, tol);
    KR_CHECK_NEAR(to_double(a.z), z, tol);
}

// Same rotation (q or −q): the angle of a·b⁻¹, 2·atan2(|v|, |w|), is at most `tol` radians.
template <typename T>
void check_same_rotation(quat<T> a, quat<T> b, double tol) {
    const quat<double> ad{to_double(a.w), to_double(a.x), to_double(a.y), to_double(a.z)};
    const quat<double> bd{to_double(b.w), to_double(b.x), to_double(b.y), to_double(b.z)};
    const quat<double> d = normalized(ad) * conjugate(normalized(bd));
    const double w = d.w < 0 ? -d.w : d.w;
    KR_CHECK_NEAR(2 * kr::core::atan2(length(d.vec()), w), 0.0, tol);
}

template <typename T>
quat<T> random_unit(kr::test::test_rng& rng) {
    const quat<double> q =
        normalized(quat<double>{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
    return {c<T>(q.w), c<T>(q.x), c<T>(q.y), c<T>(q.z)};
}

template <typename T>
void basis_products() {
    const T one(1), zero(0);
    const quat<T> i{zero, one, zero, zero}, j{zero, zero, one, zero}, k{zero, zero, zero, one};
    KR_CHECK(i * j == k);
    KR_CHECK(j * i == -k); // the product does not commute
    KR_CHECK(j * k == i);
    KR_CHECK(k * i == j);
    KR_CHECK(i * i == (quat<T>{-one, zero, zero, zero}));
    KR_CHECK(i * j * k == (quat<T>{-one, zero, zero, zero}));
}

template <typename T>
void quarter_turn_about_z() {
    const double tol = tolerance<T>::value;
    const quat<T> q = from_axis_angle(vec3<T>{T(0), T(0), T(1)}, c<T>(1.5707963267948966));
    check_vec(rotate(q, vec3<T>{T(1), T(0), T(0)}), 0, 1, 0, tol);
    check_vec(rotate_sandwich(q, vec3<T>{T(1), T(0), T(0)}), 0, 1, 0, tol);
    check_vec(to_matrix(q) * vec3<T>{T(1), T(0), T(0)}, 0, 1, 0, tol);
    check_vec(rotate(q, vec3<T>{T(0), T(1), T(0)}), -1, 0, 0, tol);
}

template <typename T>
void round_trips() {
    const double tol = tolerance<T>::value;
    kr::test::test_rng rng(2024);
    for (int n = 0; n < 40; ++n) {
        const quat<T> q = random_unit<T>(rng);
        KR_CHECK_NEAR(to_double(norm(q)), 1.0, tol);
        check_same_rotation(to_quat(to_matrix(q)), q, tol);
        const axis_angle<T> aa = to_axis_angle(q);
        check_same_rotation(from_axis_angle(aa.axis, aa.angle), q, tol);
        for (int o = 0; o < euler_order_count; ++o) {
            const auto order = static_cast<euler_order>(o);
            check_same_rotation(from_euler(order, to_euler(q, order)), q, 4 * tol);
        }
        // q·q⁻¹ = 1, also for a non-unit q.
        const quat<T> big = q * c<T>(1.75);
        const quat<T> one = big * inverse(big);
        KR_CHECK_NEAR(to_double(one.w), 1.0, 4 * tol);
        KR_CHECK_NEAR(to_double(one.x) + to_double(one.y) + to_double(one.z), 0.0, 8 * tol);
        // Composition: (a·b) rotates like b then a.
        const quat<T> b = random_unit<T>(rng);
        const vec3<T> v{c<T>(0.3), c<T>(-0.6), c<T>(0.5)};
        const vec3<T> direct = rotate(q * b, v);
        const vec3<T> stepwise = rotate(q, rotate(b, v));
        check_vec(direct, to_double(stepwise.x), to_double(stepwise.y), to_double(stepwise.z), 4 * tol);
    }
}

template <typename T>
void gimbal_lock_rebuilds() {
    const double tol = tolerance<T>::value;
    // Middle angle exactly at and just beside lock, for every order.
    const double half_pi = 1.5707963267948966;
    const double middles_tb[] = {half_pi, -half_pi, half_pi - 1e-6, -half_pi + 1e-6};
    const double middles_proper[] = {0.0, 3.141592653589793, 1e-6, 3.141592653589793 - 1e-6};
    for (int o = 0; o < euler_order_count; ++o) {
        const auto order = static_cast<euler_order>(o);
        for (int m = 0; m < 4; ++m) {
            const double mid = is_proper(order) ? middles_proper[m] : middles_tb[m];
            const quat<T> q = from_euler(order, vec3<T>{c<T>(0.7), c<T>(mid), c<T>(-0.4)});
            const vec3<T> e = to_euler(q, order);
            check_same_rotation(from_euler(order, e), q, 8 * tol);
        }
    }
}

template <typename T>
void fixed_against_double() {
    kr::test::test_rng rng(99);
    const double tol = tolerance<T>::value;
    for (int n = 0; n < 40; ++n) {
        const quat<double> qd = random_unit<double>(rng);
        const quat<T> qf{c<T>(qd.w), c<T>(qd.x), c<T>(qd.y), c<T>(qd.z)};
        const vec3<double> vd{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)};
        const vec3<T> vf{c<T>(vd.x), c<T>(vd.y), c<T>(vd.z)};
        const vec3<double> rd = rotate(qd, vd);
        check_vec(rotate(qf, vf), rd.x, rd.y, rd.z, 4 * tol);
        const mat3<double> md = to_matrix(qd);
        const mat3<T> mf = to_matrix(qf);
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) {
                KR_CHECK_NEAR(to_double(mf.m[i][j]), md.m[i][j], 4 * tol);
            }
        }
    }
}

} // namespace

KR_TEST(quat_basis_products) {
    basis_products<float>();
    basis_products<double>();
    basis_products<q16_16>();
    basis_products<q3_29>();
}

KR_TEST(quat_quarter_turn_about_z_maps_x_to_y) {
    quarter_turn_about_z<float>();
    quarter_turn_about_z<double>();
    quarter_turn_about_z<q16_16>();
    quarter_turn_about_z<q3_29>();
}

KR_TEST(rotation_round_trips) {
    round_trips<float>();
    round_trips<double>();
    round_trips<q16_16>();
    round_trips<q3_29>();
}

KR_TEST(euler_gimbal_lock_rebuilds) {
    gimbal_lock_rebuilds<float>();
    gimbal_lock_rebuilds<double>();
    gimbal_lock_rebuilds<q16_16>();
    gimbal_lock_rebuilds<q3_29>();
}

KR_TEST(fixed_geometry_against_double) {
    fixed_against_double<q16_16>();
    fixed_against_double<q3_29>();
}

KR_TEST(euler_order_names_parse) {
    for (int o = 0; o < euler_order_count; ++o) {
        euler_order parsed{};
        const auto order = static_cast<euler_order>(o);
        KR_CHECK(parse_euler_order(name_of(order), parsed) && parsed == order);
    }
    euler_order out = euler_order::xyz;
    KR_CHECK(parse_euler_order("zyx", out) && out == euler_order::zyx);
    KR_CHECK(!parse_euler_order("XXY", out));
    KR_CHECK(!parse_euler_order("XY", out));
    KR_CHECK(!parse_euler_order("XYZW", out));
}
