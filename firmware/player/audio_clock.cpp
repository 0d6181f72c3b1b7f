#include "kr/firmware/player/audio_clock.hpp"

#include <algorithm>
#include <cmath>

namespace kr::player {

audio_clock::audio_clock(const hal::audio_output& card, const audio_clock_options& options) noexcept
    : m_card(card), m_options(options), m_period_us(1e6 / std::max(1, options.tick_rate_hz)) {
    restart();
}

void audio_clock::restart() noexcept {
    m_first = m_count = 0;
    m_sequence = m_card.position().sequence; // readings from before this play are not about it
    m_fitted = false;
    m_tick = -1;
    m_show_us = 0;
    m_advance_us = m_period_us;
    m_stats = {};
    ++m_generation;
}

void audio_clock::add(const hal::audio_position& p) noexcept {
    if (p.sequence == 0 || p.sequence == m_sequence) {
        return;
    }
    m_sequence = p.sequence;
    ++m_stats.readings;
    double expected_us = 0;
    if (heard_at(p.at, expected_us) && std::abs(static_cast<double>(p.frame) * 1e6 / m_card.sample_rate() -
                                                expected_us) > static_cast<double>(m_options.jump_us)) {
        // The card jumped (a seek, a stall, a restart after an underrun): the readings before
        // say nothing about the stream now.
        m_first = m_count = 0;
        m_fitted = false;
    }
    if (m_count == capacity) {
        m_first = (m_first + 1) % capacity;
        --m_count;
    }
    m_window[(m_first + m_count) % capacity] = {p.at, p.frame};
    ++m_count;
    // Keep the window: readings older than window_us before the newest go.
    while (m_count > 1 && p.at - m_window[m_first].at > m_options.window_us) {
        m_first = (m_first + 1) % capacity;
        --m_count;
    }
}

void audio_clock::fit() noexcept {
    m_fitted = false;
    if (m_count < 4) {
        return;
    }
    const double nominal = m_card.sample_rate() / 1e6; // frames per µs
    m_t0 = m_window[(m_first + m_count - 1) % capacity].at;
    // Least squares of frame on time over the readings `use` accepts.
    auto line = [&](auto use, double& a, double& b) {
        double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
        const double y0 = static_cast<double>(m_window[m_first].frame); // keeps the sums small
        for (std::size_t i = 0; i < m_count; ++i) {
            const reading& r = m_window[(m_first + i) % capacity];
            const double x = static_cast<double>(r.at - m_t0);
            const double y = static_cast<double>(r.frame) - y0;
            if (!use(x, y + y0)) {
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
        return b > 0.5 * nominal && b < 1.5 * nominal; // a card that plays, near its rate
    };
    double a = 0, b = 0;
    if (!line([](double, double) { return true; }, a, b)) {
        return;
    }
    // Second pass: without the readings further than outlier_us off the first line.
    const double limit = static_cast<double>(m_options.outlier_us) * b;
    std::uint64_t rejected = 0;
    double a2 = 0, b2 = 0;
    const bool second = line(
        [&](double x, double y) {
            const bool near = std::abs(y - (a + b * x)) <= limit;
            rejected += near ? 0 : 1;
            return near;
        },
        a2, b2);
    m_stats.rejected = rejected;
    m_a = second ? a2 : a;
    m_b = second ? b2 : b;
    m_fitted = true;
    m_stats.rate_ratio = m_b / nominal;
}

bool audio_clock::heard_at(core::micros t, double& show_us) const noexcept {
    if (!m_fitted) {
        return false;
    }
    const double frame = m_a + m_b * static_cast<double>(t - m_t0);
    show_us = frame * 1e6 / m_card.sample_rate();
    return true;
}

void audio_clock::on_tick(std::int64_t j, core::micros now) noexcept {
    if (j == m_tick) {
        return;
    }
    add(m_card.position());
    fit();
    const bool was_locked = m_stats.locked;
    double target = 0;
    bool have = heard_at(now - m_options.latency_us, target);
    if (!have && m_count > 0) {
        // Too few readings for a line (the first ones, or just after a jump): the newest one,
        // at the last fitted rate.
        const reading& r = m_window[(m_first + m_count - 1) % capacity];
        target = (static_cast<double>(r.frame) * 1e6 / m_card.sample_rate()) +
                 static_cast<double>(now - m_options.latency_us - r.at) * m_stats.rate_ratio;
        have = true;
    }
    const double ticks = m_tick < 0 ? 0 : static_cast<double>(j - m_tick);
    const double predicted = m_tick < 0 ? 0 : m_show_us + ticks * m_advance_us;
    m_tick = j;
    if (!have) {
        // Nothing from the card yet (or it stalled): free-run at the nominal pace.
        m_show_us = predicted;
        m_advance_us = m_period_us;
        return;
    }
    m_advance_us = m_period_us * std::clamp(m_stats.rate_ratio, 0.9, 1.1);
    if (target <= 0 && !m_stats.locked) {
        // Before the first frame is heard the show holds its first frame: the motion waits.
        m_show_us = 0;
        return;
    }
    target = std::max(0.0, target);
    const double error = target - predicted;
    const double slew = m_options.max_slew * m_period_us * std::max(1.0, ticks);
    if (!was_locked || std::abs(error) > static_cast<double>(m_options.jump_us)) {
        // The first lock, or a seek or stall: to the card at once (the look-ahead is re-sampled).
        m_show_us = target;
        ++m_generation;
        ++m_stats.jumps;
    } else {
        m_show_us = predicted + std::clamp(error, -slew, slew);
    }
    m_stats.locked = true;
    m_stats.last_error = static_cast<core::micros>(std::llround(m_show_us - target));
}

core::micros audio_clock::elapsed(std::int64_t j) const noexcept {
    if (m_tick < 0) {
        return static_cast<core::micros>(std::llround(static_cast<double>(j) * m_period_us));
    }
    const double t = m_show_us + static_cast<double>(j - m_tick) * m_advance_us;
    return static_cast<core::micros>(std::llround(std::max(0.0, t)));
}

} // namespace kr::player
