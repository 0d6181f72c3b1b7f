#include "kr/firmware/player/timecode_chase.hpp"

#include <cmath>

namespace kr::player {

const char* to_string(chase_state s) noexcept {
    switch (s) {
    case chase_state::waiting: return "waiting";
    case chase_state::locking: return "locking";
    case chase_state::locked: return "locked";
    case chase_state::freewheel: return "freewheel";
    case chase_state::stopped: return "stopped";
    }
    return "?";
}

timecode_chase::timecode_chase(const timecode_options& options) noexcept
    : m_options(options), m_line(2'000'000, 1000, options.relocate_us),
      m_follower({options.tick_rate_hz, 0.05, options.relocate_us}) {}

void timecode_chase::add_frame(core::micros at, double timecode_s) noexcept {
    ++m_stats.frames;
    const double show_us = (timecode_s - m_options.tc_start_s) * 1e6;
    const double frame_us = 1e6 / m_options.frames_per_second;
    if (m_state == chase_state::waiting || m_state == chase_state::locking || m_state == chase_state::stopped) {
        // Locking: each frame one frame on from the last, in timecode and in time (±25 %).
        const bool follows = m_agreeing > 0 && std::abs(show_us - m_last_show_us - frame_us) < 0.25 * frame_us &&
                             std::abs(static_cast<double>(at - m_last_at) - frame_us) < 0.25 * frame_us;
        if (m_agreeing > 0 && !follows) {
            ++m_stats.invalid;
        }
        m_agreeing = follows ? m_agreeing + 1 : 1;
        m_last_at = at;
        m_last_show_us = show_us;
        m_state = chase_state::locking;
        if (m_agreeing < m_options.lock_frames) {
            return;
        }
        m_line.clear();
        m_follower.unlock(); // the first lock (or a lock again after a stop) is taken at once
        m_state = chase_state::locked;
    }
    if (m_line.add(at, show_us)) {
        ++m_stats.relocations; // the timecode jumped: the show relocates to it
        m_follower.unlock();
    }
    m_last_at = at;
    m_last_show_us = show_us;
    if (m_state == chase_state::freewheel) {
        m_state = chase_state::locked;
    }
}

void timecode_chase::on_tick(std::int64_t j, core::micros now) noexcept {
    const double frame_us = 1e6 / m_options.frames_per_second;
    if (m_state == chase_state::locked && static_cast<double>(now - m_last_at) > 3 * frame_us) {
        m_state = chase_state::freewheel; // frames stopped coming: run on at the timecode's rate
        ++m_stats.dropouts;
    }
    if (m_state == chase_state::freewheel && now - m_last_at > m_options.freewheel_us) {
        m_state = chase_state::stopped; // the timecode has stopped
        m_agreeing = 0;
    }
    double target = 0;
    const bool following = m_state == chase_state::locked || m_state == chase_state::freewheel;
    if (following && m_line.at(now, target)) {
        m_follower.follow(j, true, target, m_line.rate(), false);
    } else {
        m_follower.hold(j); // waiting, locking (at the first frame), stopped (where it stopped)
    }
}

timecode_stats timecode_chase::stats() const noexcept {
    timecode_stats s = m_stats;
    s.jumps = m_follower.jumps();
    s.last_error = m_follower.last_error();
    s.rate_ratio = m_line.rate();
    return s;
}

} // namespace kr::player
