#include "kr/firmware/player/audio_clock.hpp"

namespace kr::player {

audio_clock::audio_clock(const hal::audio_output& card, const audio_clock_options& options) noexcept
    : m_card(card), m_options(options), m_line(options.window_us, options.outlier_us, options.jump_us),
      m_follower({options.tick_rate_hz, options.max_slew, options.jump_us}) {
    restart();
}

void audio_clock::restart() noexcept {
    m_line.clear();
    m_sequence = m_card.position().sequence; // readings from before this play are not about it
    m_readings = 0;
    m_follower.restart();
}

bool audio_clock::heard_at(core::micros t, double& show_us) const noexcept {
    return m_line.fitted() && m_line.at(t, show_us);
}

void audio_clock::on_tick(std::int64_t j, core::micros now) noexcept {
    const hal::audio_position p = m_card.position();
    if (p.sequence != 0 && p.sequence != m_sequence) {
        m_sequence = p.sequence;
        ++m_readings;
        (void)m_line.add(p.at, static_cast<double>(p.frame) * 1e6 / m_card.sample_rate());
    }
    // The line once it has readings enough; before, the show holds (or, after a jump, runs on).
    double target = 0;
    const bool have = m_line.count() >= m_options.lock_readings && m_line.at(now - m_options.latency_us, target);
    m_follower.follow(j, have, target, m_line.rate(), true);
}

audio_clock_stats audio_clock::stats() const noexcept {
    audio_clock_stats s;
    s.readings = m_readings;
    s.rejected = m_line.rejected();
    s.jumps = m_follower.jumps();
    s.rate_ratio = m_line.rate();
    s.last_error = m_follower.last_error();
    s.locked = m_follower.locked();
    return s;
}

} // namespace kr::player
