#include "kr/firmware/player/group_follower.hpp"

#include <utility>

namespace kr::player {

std::uint64_t show_key(std::string_view name) noexcept {
    std::uint64_t h = 14695981039346656037ULL;
    for (const char c : name) {
        h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
    }
    return h;
}

group_follower::group_follower(const group_follow_options& options, std::shared_ptr<group_positions> positions) noexcept
    // Positions are stamped where they were made: a reading more than 5 ms off the others is
    // not network delay but a clock that stepped, and is left out of the fit.
    : m_options(options), m_positions(std::move(positions)), m_line(options.window_us, 5'000, options.jump_us),
      m_follower({options.tick_rate_hz, options.max_slew, options.jump_us}) {}

void group_follower::on_tick(std::int64_t j, core::micros now) noexcept {
    if (!m_started) {
        m_started = true;
        m_first_frame = now - core::tick_time(j, m_options.tick_rate_hz);
    }
    if (m_positions && m_positions->take()) {
        const group_position& p = m_positions->front();
        // Half a period of slack: the master's first frame may be that instant on its own grid.
        const core::micros half = core::tick_time(1, m_options.tick_rate_hz) / 2;
        if (p.show_key != m_options.show_key || p.at < m_first_frame - half) {
            ++m_stats.ignored;
        } else {
            ++m_stats.readings;
            if (m_line.add(p.at, static_cast<double>(p.play_time_us - m_options.from_us))) {
                m_follower.unlock(); // the master jumped: so does this play, at once
            }
            m_have = true;
        }
    }
    double target = 0;
    if (m_have && m_line.at(now, target)) {
        m_follower.follow(j, true, target, m_line.rate(), false);
    }
}

group_follow_stats group_follower::stats() const noexcept {
    group_follow_stats s = m_stats;
    s.jumps = m_follower.jumps();
    s.last_error = m_follower.last_error();
    s.rate = m_line.rate();
    s.locked = m_follower.locked();
    return s;
}

} // namespace kr::player
