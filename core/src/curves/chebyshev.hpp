// Polynomial interpolation at Chebyshev nodes, for the certified fits (quat_fit.cpp,
// scalar_fit.cpp): the nodes of degree n − 1 on [−1, 1], and the monomial coefficients of the
// polynomial through given values there.
#pragma once

#include "kr/core/number/scalar.hpp"

namespace kr::core::detail {

inline constexpr double chebyshev_pi = 3.14159265358979323846;

/// Node k of n, in increasing order: u_k = −cos(π(k + ½)/n).
inline double chebyshev_node(int k, int n) { return -cos(chebyshev_pi * (k + 0.5) / n); }

/// mono[i] multiplies u^i in the polynomial of degree n − 1 through value[k] at chebyshev_node(k,
/// n): its Chebyshev coefficients, then T_{j+1} = 2u·T_j − T_{j−1} as coefficient arrays. n ≤ 16.
inline void chebyshev_interpolant(const double* value, int n, double* mono) {
    double t_prev[16] = {}, t_cur[16] = {};
    t_cur[0] = 1; // T_0
    for (int i = 0; i < n; ++i) {
        mono[i] = 0;
    }
    for (int j = 0; j < n; ++j) {
        double cj = 0;
        for (int k = 0; k < n; ++k) {
            cj += value[k] * cos(j * chebyshev_pi * (k + 0.5) / n);
        }
        // cos(j·acos(node)) with node = −cos(π(k + ½)/n): T_j(−x) = (−1)^j T_j(x).
        cj *= (j % 2 == 0 ? 1.0 : -1.0) * 2.0 / n;
        if (j == 0) {
            cj /= 2;
        }
        for (int i = 0; i < n; ++i) {
            mono[i] += cj * t_cur[i];
        }
        double t_next[16] = {};
        for (int i = 0; i < n; ++i) {
            t_next[i] = j == 0 ? (i > 0 ? t_cur[i - 1] : 0) : 2 * (i > 0 ? t_cur[i - 1] : 0) - t_prev[i];
        }
        for (int i = 0; i < n; ++i) {
            t_prev[i] = t_cur[i];
            t_cur[i] = t_next[i];
        }
    }
}

} // namespace kr::core::detail
