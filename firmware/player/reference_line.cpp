#include "kr/firmware/player/reference_line.hpp"

#include <algorithm>
#include <cmath>

namespace kr::player {

void reference_line::clear() noexcept {
    m_first = m_count = 0;
    m_fitted = false;
}

bool reference_line::add(core::micros at, double position_us) noexcept {
    double expected = 0;
    const bool jumped =
        m_fitted && at_line(at, expected) && std::abs(position_us - expected) > static_cast<double>(m_jump_us);
    if (jumped) {
        clear();
    }
    if (m_count == capacity) {
        m_first = (m_first + 1) % capacity;
        --m_count;
    }
    m_window[(m_first + m_count) % capacity] = {at, position_us};
    ++m_count;
    while (m_count > 1 && at - m_window[m_first].at > m_window_us) {
        m_first = (m_first + 1) % capacity;
        --m_count;
    }
    fit();
    return jumped;
}

void reference_line::fit() noexcept {
    m_fitted = false;
    if (m_count < 4) {
        return;
    }
    m_t0 = newest().at;
    const double y0 = m_window[m_first].position; // keeps the sums small
    auto x_of = [&](std::size_t i) { return static_cast<double>(m_window[(m_first + i) % capacity].at - m_t0); };
    auto y_of = [&](std::size_t i) { return m_window[(m_first + i) % capacity].position - y0; };
    // Least squares through the readings whose residual about (a, b) is within `limit` of
    // `centre` (all of them when limit < 0).
    auto line = [&](double a, double b, double centre, double limit, double& a2, double& b2) {
        double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (std::size_t i = 0; i < m_count; ++i) {
            const double x = x_of(i), y = y_of(i);
            if (limit >= 0 && std::abs(y - (a + b * x) - centre) > limit) {
                continue;
            }
            n += 1;
            sx += x;
            sy += y;
            sxx += x * x;
            sxy += x * y;
        }
        const double d = n * sxx - sx * sx;
        if (n < 4 || d <= 0) {
            return false;
        }
        b2 = (n * sxy - sx * sy) / d;
        a2 = (sy - b2 * sx) / n;
        return b2 > 0.5 && b2 < 1.5; // a clock that runs, near its rate
    };
    double a = 0, b = 0;
    if (!line(0, 0, 0, -1, a, b)) {
        return;
    }
    // Twice: the median and the median absolute deviation of the residuals about the line say
    // where the core of the readings is and how wide; the line is fitted again through the
    // core alone. Late readings (a busy machine) all fall on one side: least squares through
    // them would be pulled toward them, the median is not (it moves only when half of the
    // readings are late).
    std::uint64_t rejected = 0;
    for (int round = 0; round < 2; ++round) {
        for (std::size_t i = 0; i < m_count; ++i) {
            m_scratch[i] = y_of(i) - (a + b * x_of(i));
        }
        const std::size_t half = m_count / 2;
        std::nth_element(m_scratch.begin(), m_scratch.begin() + half, m_scratch.begin() + m_count);
        const double centre = m_scratch[half];
        for (std::size_t i = 0; i < m_count; ++i) {
            m_scratch[i] = std::abs(m_scratch[i] - centre);
        }
        std::nth_element(m_scratch.begin(), m_scratch.begin() + half, m_scratch.begin() + m_count);
        // 1.4826 × MAD estimates the core's standard deviation; 3.5 of those keep it whole.
        const double limit = std::clamp(3.5 * 1.4826 * m_scratch[half], static_cast<double>(core_floor_us),
                                        static_cast<double>(m_outlier_us)) *
                             b;
        double a2 = 0, b2 = 0;
        if (!line(a, b, centre, limit, a2, b2)) {
            break;
        }
        rejected = 0;
        for (std::size_t i = 0; i < m_count; ++i) {
            rejected += std::abs(y_of(i) - (a + b * x_of(i)) - centre) > limit ? 1 : 0;
        }
        a = a2;
        b = b2;
    }
    m_rejected = rejected;
    m_a = a + y0;
    m_b = b;
    m_rate = b;
    m_fitted = true;
}

bool reference_line::at_line(core::micros t, double& position_us) const noexcept {
    if (!m_fitted) {
        return false;
    }
    position_us = m_a + m_b * static_cast<double>(t - m_t0);
    return true;
}

bool reference_line::at(core::micros t, double& position_us) const noexcept {
    if (at_line(t, position_us)) {
        return true;
    }
    if (m_count == 0) {
        return false;
    }
    const reading& r = newest();
    position_us = r.position + static_cast<double>(t - r.at) * m_rate;
    return true;
}

} // namespace kr::player
