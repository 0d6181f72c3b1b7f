// One vocabulary of scalar operations for every number type the core is instantiated with
// (float, double, fixed<Frac>), so geometry and curve templates are written once.
//
// For float/double the functions forward to <cmath>; for fixed they are the integer
// implementations of fixed_math.hpp. Constants come from scalar_traits<T>, exact for floating
// point and correctly rounded for fixed.
#pragma once

#include <cmath>

#include "kr/core/number/fixed.hpp"
#include "kr/core/number/fixed_math.hpp"

namespace kr::core {

template <typename T>
struct scalar_traits;

template <>
struct scalar_traits<float> {
    static constexpr float from_double(double v) noexcept { return static_cast<float>(v); }
    static constexpr double to_double(float v) noexcept { return v; }
    static constexpr float pi() noexcept { return 3.14159265358979323846f; }
    /// Below this a vector is treated as zero length (direction undefined).
    static constexpr float tiny() noexcept { return 1e-30f; }
    /// Where an Euler extraction switches to its gimbal-lock branch (cos of the middle angle).
    /// The branch is exact only at lock and costs an error up to this value, so it sits at the
    /// rounding-noise level of the type.
    static constexpr float gimbal_threshold() noexcept { return 4 * 1.1920929e-7f; } // 4 ε
};

template <>
struct scalar_traits<double> {
    static constexpr double from_double(double v) noexcept { return v; }
    static constexpr double to_double(double v) noexcept { return v; }
    static constexpr double pi() noexcept { return 3.14159265358979323846; }
    static constexpr double tiny() noexcept { return 1e-300; }
    static constexpr double gimbal_threshold() noexcept { return 4 * 2.220446049250313e-16; } // 4 ε
};

template <int Frac>
struct scalar_traits<fixed<Frac>> {
    using type = fixed<Frac>;
    static constexpr type from_double(double v) noexcept { return type::from_double(v); }
    static constexpr double to_double(type v) noexcept { return v.to_double(); }
    static constexpr type pi() noexcept { return type::from_double(3.14159265358979323846); }
    static constexpr type tiny() noexcept { return type::from_raw(0); }
    static constexpr type gimbal_threshold() noexcept { return type::from_raw(4); } // 4 LSB
};

/// A constant of type T from a double literal (exact for double, rounded otherwise).
template <typename T>
[[nodiscard]] constexpr T from_double(double v) noexcept {
    return scalar_traits<T>::from_double(v);
}

template <typename T>
[[nodiscard]] constexpr double to_double(T v) noexcept {
    return scalar_traits<T>::to_double(v);
}

[[nodiscard]] inline float sqrt(float x) noexcept { return std::sqrt(x); }
[[nodiscard]] inline double sqrt(double x) noexcept { return std::sqrt(x); }
[[nodiscard]] inline float sin(float x) noexcept { return std::sin(x); }
[[nodiscard]] inline double sin(double x) noexcept { return std::sin(x); }
[[nodiscard]] inline float cos(float x) noexcept { return std::cos(x); }
[[nodiscard]] inline double cos(double x) noexcept { return std::cos(x); }
[[nodiscard]] inline float atan2(float y, float x) noexcept { return std::atan2(y, x); }
[[nodiscard]] inline double atan2(double y, double x) noexcept { return std::atan2(y, x); }
// Floating-point lengths: plain √Σ like GLM and Eigen (fast; fine at the magnitudes used here).
[[nodiscard]] inline float hypot(float a, float b) noexcept { return std::sqrt(a * a + b * b); }
[[nodiscard]] inline double hypot(double a, double b) noexcept { return std::sqrt(a * a + b * b); }
[[nodiscard]] inline float hypot(float a, float b, float c) noexcept { return std::sqrt(a * a + b * b + c * c); }
[[nodiscard]] inline double hypot(double a, double b, double c) noexcept { return std::sqrt(a * a + b * b + c * c); }
[[nodiscard]] inline float hypot(float a, float b, float c, float d) noexcept {
    return std::sqrt(a * a + b * b + c * c + d * d);
}
[[nodiscard]] inline double hypot(double a, double b, double c, double d) noexcept {
    return std::sqrt(a * a + b * b + c * c + d * d);
}
[[nodiscard]] inline float exp2(float x) noexcept { return std::exp2(x); }
[[nodiscard]] inline double exp2(double x) noexcept { return std::exp2(x); }
[[nodiscard]] inline float abs(float x) noexcept { return std::fabs(x); }
[[nodiscard]] inline double abs(double x) noexcept { return std::fabs(x); }

/// acos with its argument clamped to [−1, 1] (rounding can push a cosine just past 1).
[[nodiscard]] inline float acos(float x) noexcept { return std::acos(x > 1.f ? 1.f : (x < -1.f ? -1.f : x)); }
[[nodiscard]] inline double acos(double x) noexcept { return std::acos(x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x)); }
[[nodiscard]] inline float asin(float x) noexcept { return std::asin(x > 1.f ? 1.f : (x < -1.f ? -1.f : x)); }
[[nodiscard]] inline double asin(double x) noexcept { return std::asin(x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x)); }

} // namespace kr::core
