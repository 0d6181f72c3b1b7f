// Core benchmarks with their baselines in the same run. After Google Benchmark's usual table,
// a second table gives each keyrig operation's time as a ratio of its baseline (a floating-point
// libm call, or the same operation in GLM and Eigen), so the numbers mean something on any machine.
#define GLM_ENABLE_EXPERIMENTAL
#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "ratio_reporter.hpp"
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "kr/core/geometry/euler.hpp"
#include "kr/core/geometry/rotation_matrix.hpp"
#include "kr/core/number/fixed_math.hpp"

namespace {
using namespace kr::core;

constexpr std::size_t input_count = 1024; // a power of two: index with & (input_count − 1)

struct inputs {
    std::array<double, input_count> angle{};
    std::array<double, input_count> positive{};
    std::array<quat<double>, input_count> q{};
    std::array<vec3<double>, input_count> v{};
    inputs() {
        std::uint64_t s = 12345;
        auto next = [&s] {
            s = s * 6364136223846793005ull + 1442695040888963407ull;
            return static_cast<double>(s >> 11) / 9007199254740992.0;
        };
        for (std::size_t i = 0; i < input_count; ++i) {
            angle[i] = (next() * 2 - 1) * 3.1;
            positive[i] = next() * 100 + 0.01;
            q[i] = normalized(quat<double>{next() - 0.5, next() - 0.5, next() - 0.5, next() - 0.5});
            v[i] = {next() - 0.5, next() - 0.5, next() - 0.5};
        }
    }
};
const inputs& data() {
    static const inputs d;
    return d;
}

template <typename T, typename Source>
std::vector<T> convert_all(const Source& src) {
    std::vector<T> out;
    for (const auto& x : src) {
        out.push_back(from_double<T>(x));
    }
    return out;
}

// Unary scalar benchmarks: f over a ring of inputs.
template <typename T, typename F>
void run_unary(benchmark::State& state, const std::vector<T>& xs, F f) {
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(f(xs[i++ & (input_count - 1)]));
    }
}

void BM_sqrt_float(benchmark::State& s) {
    static const auto xs = convert_all<float>(data().positive);
    run_unary(s, xs, [](float x) { return std::sqrt(x); });
}
void BM_sqrt_q16_16(benchmark::State& s) {
    static const auto xs = convert_all<q16_16>(data().positive);
    run_unary(s, xs, [](q16_16 x) { return kr::core::sqrt(x); });
}
void BM_sin_float(benchmark::State& s) {
    static const auto xs = convert_all<float>(data().angle);
    run_unary(s, xs, [](float x) { return std::sin(x); });
}
void BM_sin_q16_16(benchmark::State& s) {
    static const auto xs = convert_all<q16_16>(data().angle);
    run_unary(s, xs, [](q16_16 x) { return kr::core::sin(x); });
}
void BM_sin_q3_29(benchmark::State& s) {
    static const auto xs = convert_all<q3_29>(data().angle);
    run_unary(s, xs, [](q3_29 x) { return kr::core::sin(x); });
}
void BM_atan2_float(benchmark::State& s) {
    static const auto xs = convert_all<float>(data().angle);
    run_unary(s, xs, [](float x) { return std::atan2(x, 0.7f); });
}
void BM_atan2_q16_16(benchmark::State& s) {
    static const auto xs = convert_all<q16_16>(data().angle);
    run_unary(s, xs, [](q16_16 x) { return kr::core::atan2(x, q16_16::from_double(0.7)); });
}
void BM_mul_float(benchmark::State& s) {
    static const auto xs = convert_all<float>(data().angle);
    run_unary(s, xs, [](float x) { return x * 1.2345f; });
}
void BM_mul_q16_16(benchmark::State& s) {
    static const auto xs = convert_all<q16_16>(data().angle);
    run_unary(s, xs, [](q16_16 x) { return x * q16_16::from_double(1.2345); });
}

// Quaternion products.
void BM_quat_mul_keyrig(benchmark::State& state) {
    const auto& q = data().q;
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(q[i & (input_count - 1)] * q[(i + 1) & (input_count - 1)]);
        ++i;
    }
}
void BM_quat_mul_glm(benchmark::State& state) {
    std::vector<glm::dquat> q;
    for (const auto& x : data().q)
        q.emplace_back(x.w, x.x, x.y, x.z);
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(q[i & (input_count - 1)] * q[(i + 1) & (input_count - 1)]);
        ++i;
    }
}
void BM_quat_mul_eigen(benchmark::State& state) {
    std::vector<Eigen::Quaterniond> q;
    for (const auto& x : data().q)
        q.emplace_back(x.w, x.x, x.y, x.z);
    std::size_t i = 0;
    for (auto _ : state) {
        Eigen::Quaterniond r = q[i & (input_count - 1)] * q[(i + 1) & (input_count - 1)];
        benchmark::DoNotOptimize(r);
        ++i;
    }
}
void BM_quat_mul_keyrig_q3_29(benchmark::State& state) {
    std::vector<quat<q3_29>> q;
    for (const auto& x : data().q)
        q.push_back(
            {from_double<q3_29>(x.w), from_double<q3_29>(x.x), from_double<q3_29>(x.y), from_double<q3_29>(x.z)});
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(q[i & (input_count - 1)] * q[(i + 1) & (input_count - 1)]);
        ++i;
    }
}

// Rotating a vector.
void BM_rotate_keyrig(benchmark::State& state) {
    const auto& d = data();
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(rotate(d.q[i & (input_count - 1)], d.v[i & (input_count - 1)]));
        ++i;
    }
}
void BM_rotate_sandwich_keyrig(benchmark::State& state) {
    const auto& d = data();
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(rotate_sandwich(d.q[i & (input_count - 1)], d.v[i & (input_count - 1)]));
        ++i;
    }
}
void BM_rotate_glm(benchmark::State& state) {
    std::vector<glm::dquat> q;
    std::vector<glm::dvec3> v;
    for (const auto& x : data().q)
        q.emplace_back(x.w, x.x, x.y, x.z);
    for (const auto& x : data().v)
        v.emplace_back(x.x, x.y, x.z);
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(q[i & (input_count - 1)] * v[i & (input_count - 1)]);
        ++i;
    }
}
void BM_rotate_eigen(benchmark::State& state) {
    std::vector<Eigen::Quaterniond> q;
    std::vector<Eigen::Vector3d> v;
    for (const auto& x : data().q)
        q.emplace_back(x.w, x.x, x.y, x.z);
    for (const auto& x : data().v)
        v.emplace_back(x.x, x.y, x.z);
    std::size_t i = 0;
    for (auto _ : state) {
        Eigen::Vector3d r = q[i & (input_count - 1)] * v[i & (input_count - 1)];
        benchmark::DoNotOptimize(r);
        ++i;
    }
}

// Quaternion to matrix.
void BM_to_matrix_keyrig(benchmark::State& state) {
    const auto& q = data().q;
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(to_matrix(q[i++ & (input_count - 1)]));
    }
}
void BM_to_matrix_glm(benchmark::State& state) {
    std::vector<glm::dquat> q;
    for (const auto& x : data().q)
        q.emplace_back(x.w, x.x, x.y, x.z);
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(glm::mat3_cast(q[i++ & (input_count - 1)]));
    }
}
void BM_to_matrix_eigen(benchmark::State& state) {
    std::vector<Eigen::Quaterniond> q;
    for (const auto& x : data().q)
        q.emplace_back(x.w, x.x, x.y, x.z);
    std::size_t i = 0;
    for (auto _ : state) {
        Eigen::Matrix3d m = q[i++ & (input_count - 1)].toRotationMatrix();
        benchmark::DoNotOptimize(m);
    }
}

// Euler extraction (ZYX).
void BM_to_euler_keyrig(benchmark::State& state) {
    const auto& q = data().q;
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(to_euler(q[i++ & (input_count - 1)], euler_order::zyx));
    }
}
void BM_to_euler_eigen(benchmark::State& state) {
    std::vector<Eigen::Matrix3d> m;
    for (const auto& x : data().q)
        m.push_back(Eigen::Quaterniond(x.w, x.x, x.y, x.z).toRotationMatrix());
    std::size_t i = 0;
    for (auto _ : state) {
        // Eigen extracts from a matrix; ours includes the quaternion→matrix step.
        Eigen::Vector3d e = m[i++ & (input_count - 1)].eulerAngles(2, 1, 0);
        benchmark::DoNotOptimize(e);
    }
}

BENCHMARK(BM_mul_float);
BENCHMARK(BM_mul_q16_16);
BENCHMARK(BM_sqrt_float);
BENCHMARK(BM_sqrt_q16_16);
BENCHMARK(BM_sin_float);
BENCHMARK(BM_sin_q16_16);
BENCHMARK(BM_sin_q3_29);
BENCHMARK(BM_atan2_float);
BENCHMARK(BM_atan2_q16_16);
BENCHMARK(BM_quat_mul_keyrig);
BENCHMARK(BM_quat_mul_keyrig_q3_29);
BENCHMARK(BM_quat_mul_glm);
BENCHMARK(BM_quat_mul_eigen);
BENCHMARK(BM_rotate_keyrig);
BENCHMARK(BM_rotate_sandwich_keyrig);
BENCHMARK(BM_rotate_glm);
BENCHMARK(BM_rotate_eigen);
BENCHMARK(BM_to_matrix_keyrig);
BENCHMARK(BM_to_matrix_glm);
BENCHMARK(BM_to_matrix_eigen);
BENCHMARK(BM_to_euler_keyrig);
BENCHMARK(BM_to_euler_eigen);

// Which benchmark is compared with which baseline.
const std::vector<kr::bench::comparison> comparisons = {
    {"BM_mul_q16_16", "BM_mul_float"},
    {"BM_sqrt_q16_16", "BM_sqrt_float"},
    {"BM_sin_q16_16", "BM_sin_float"},
    {"BM_sin_q3_29", "BM_sin_float"},
    {"BM_atan2_q16_16", "BM_atan2_float"},
    {"BM_quat_mul_keyrig", "BM_quat_mul_glm"},
    {"BM_quat_mul_keyrig", "BM_quat_mul_eigen"},
    {"BM_quat_mul_keyrig_q3_29", "BM_quat_mul_glm"},
    {"BM_rotate_keyrig", "BM_rotate_glm"},
    {"BM_rotate_keyrig", "BM_rotate_eigen"},
    {"BM_rotate_sandwich_keyrig", "BM_rotate_keyrig"},
    {"BM_to_matrix_keyrig", "BM_to_matrix_glm"},
    {"BM_to_matrix_keyrig", "BM_to_matrix_eigen"},
    {"BM_to_euler_keyrig", "BM_to_euler_eigen"},
};

} // namespace

int main(int argc, char** argv) { return kr::bench::run_with_ratios(argc, argv, comparisons); }
