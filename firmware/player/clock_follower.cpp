#include "kr/firmware/player/clock_follower.hpp"

#include <algorithm>
#include <cmath>

namespace kr::player {

clock_follower::clock_follower(const follower_options& options) noexcept
    : m_options(options), m_period_us(1e6 / std::max(1, options.tick_rate_hz)) {
    restart();
}

void clock_follower::restart() noexcept {
    m_tick = -1;
    m_show_us = 0;
    m_advance_us = m_period_us;
    m_locked = false;
    m_jumps = 0;
    m_last_error = 0;
    ++m_generation;
}

void clock_follower::follow(std::int64_t j, bool have, double target, double rate, bool hold_first) noexcept {
    if (j == m_tick) {
        return;
    }
    const double ticks = m_tick < 0 ? 0 : static_cast<double>(j - m_tick);
    const double predicted = m_tick < 0 ? 0 : m_show_us + ticks * m_advance_us;
    m_tick = j;
    if (!have) {
        // Before the first lock the show holds its first frame (when asked to); after it, it
        // runs on at the last rate.
        m_show_us = hold_first && !m_locked ? 0 : predicted;
        return;
    }
    m_advance_us = m_period_us * std::clamp(rate, 0.9, 1.1);
    if (hold_first && target <= 0 && !m_locked) {
        m_show_us = 0; // before the first frame is heard the show holds its first frame
        return;
    }
    target = std::max(0.0, target);
    const double error = target - predicted;
    const double slew = m_options.max_slew * m_period_us * std::max(1.0, ticks);
    if (!m_locked || std::abs(error) > static_cast<double>(m_options.jump_us)) {
        m_show_us = target; // the first lock, or a seek or stall: to the clock at once
        ++m_generation;
        ++m_jumps;
    } else {
        m_show_us = predicted + std::clamp(error, -slew, slew);
    }
    m_locked = true;
    m_last_error = static_cast<core::micros>(std::llround(m_show_us - target));
}

core::micros clock_follower::elapsed(std::int64_t j) const noexcept {
    if (m_tick < 0) {
        return static_cast<core::micros>(std::llround(static_cast<double>(j) * m_period_us));
    }
    const double t = m_show_us + static_cast<double>(j - m_tick) * m_advance_us;
    return static_cast<core::micros>(std::llround(std::max(0.0, t)));
}

} // namespace kr::player
