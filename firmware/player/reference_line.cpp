#include "kr/firmware/player/reference_line.hpp"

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
    auto line = [&](auto use, double& a, double& b) {
        double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        for (std::size_t i = 0; i < m_count; ++i) {
            const reading& r = m_window[(m_first + i) % capacity];
            const double x = static_cast<double>(r.at - m_t0);
            const double y = r.position - y0;
            if (!use(x, r.position)) {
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
        b = (n * sxy - sx * sy) / d;
        a = (sy - b * sx) / n + y0;
        return b > 0.5 && b < 1.5; // a clock that runs, near its rate
    };
    double a = 0, b = 0;
    if (!line([](double, double) { return true; }, a, b)) {
        return;
    }
    const double limit = static_cast<double>(m_outlier_us) * b;
    std::uint64_t rejected = 0;
    double a2 = 0, b2 = 0;
    const bool second = line(
        [&](double x, double y) {
            const bool near = std::abs(y - (a + b * x)) <= limit;
            rejected += near ? 0 : 1;
            return near;
        },
        a2, b2);
    m_rejected = rejected;
    m_a = second ? a2 : a;
    m_b = second ? b2 : b;
    m_rate = m_b;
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
